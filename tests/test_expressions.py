"""The expression grammar of controller specs against direct numpy arithmetic."""

import numpy as np
import pytest

from humoto_cli.mpc.affine import XY_INTERVALS, Affine, Layout
from humoto_cli.spec.expressions import ExpressionError, evaluate, parse

rng = np.random.default_rng(3)
ENV = {"a": Affine(rng.normal(size=(6, 4)), rng.normal(size=6), XY_INTERVALS),
       "b": Affine(rng.normal(size=(6, 4)), rng.normal(size=6), XY_INTERVALS),
       "s": Affine(rng.normal(size=(6, 4)), rng.normal(size=6), Layout("interval", 3, ("p", "v", "acc")))}
chi = rng.normal(size=4)
va, vb, vs = ENV["a"].value(chi), ENV["b"].value(chi), ENV["s"].value(chi)


@pytest.mark.parametrize("text, expected", [
    ("a", va), ("-a", -va), ("a + b", va + vb), ("a - 2 * b", va - 2 * vb), ("0.5*a*4", 2 * va),
    ("2 * (a - b)", 2 * (va - vb)), ("a[1]", va[[1]]), ("a[-2:]", va[-2:]), ("a[::2]", va[::2]),
    ("a.x", va[0::2]), ("a.y - b.y", va[1::2] - vb[1::2]), ("(a + b)[1:3]", (va + vb)[1:3]),
    ("1e-1 * a", 0.1 * va), ("-(a + b)", -(va + vb)), ("s.v", vs[1::3]), ("s.acc - 2 * s.p", vs[2::3] - 2 * vs[0::3]),
])
def test_values(text, expected):
    assert evaluate(parse(text), ENV.__getitem__).value(chi) == pytest.approx(expected)


@pytest.mark.parametrize("text, column, words", [
    ("a * b", 3, "number"), ("a +", 4, "end"), ("a $ b", 3, "$"), ("a[", 3, "end"), ("a.", 3, "component"),
    ("(a", 3, "')'"), ("a b", 3, "'b'"), ("a[1:2:3:4]", 10, "slice"),
])
def test_syntax_errors_name_their_column(text, column, words):
    with pytest.raises(ExpressionError) as exc:
        parse(text)
    assert exc.value.column == column and words in str(exc.value)


def test_constants_are_targets_not_terms():
    with pytest.raises(ValueError):
        evaluate(parse("a + 1"), ENV.__getitem__)
    with pytest.raises(ValueError):
        evaluate(parse("a + a[1]"), ENV.__getitem__)  # 6 rows + 1 row


@pytest.mark.parametrize("text, words", [
    ("a.z", "no component .z (components: .x, .y)"), ("s.x", "no component .x (components: .p, .v, .acc)"),
    ("a[6]", "index 6 out of range: the expression has 6 rows"), ("a[10:]", "is empty"),
])
def test_selections_that_do_not_exist_are_errors_in_words(text, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)").replace(".", r"\.").replace("[", r"\[")):
        evaluate(parse(text), ENV.__getitem__)


def test_a_component_keeps_the_shift_of_its_rows():
    """``.x`` of [x, y] pairs per interval is one row per interval: it still recedes with the horizon."""
    e = evaluate(parse("a.y"), ENV.__getitem__)
    assert e.layout == Layout("interval", 1) and e.size == 3
    assert evaluate(parse("a[1:3]"), ENV.__getitem__).layout == Layout()
