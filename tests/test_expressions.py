"""The expression grammar of controller specs against direct numpy arithmetic."""

import numpy as np
import pytest

from humoto_cli.models.affine import Affine
from humoto_cli.spec.expressions import ExpressionError, evaluate, parse

rng = np.random.default_rng(3)
ENV = {"a": Affine(rng.normal(size=(6, 4)), rng.normal(size=6)), "b": Affine(rng.normal(size=(6, 4)), rng.normal(size=6))}
chi = rng.normal(size=4)
va, vb = ENV["a"].value(chi), ENV["b"].value(chi)


@pytest.mark.parametrize("text, expected", [
    ("a", va), ("-a", -va), ("a + b", va + vb), ("a - 2 * b", va - 2 * vb), ("0.5*a*4", 2 * va),
    ("2 * (a - b)", 2 * (va - vb)), ("a[1]", va[[1]]), ("a[-2:]", va[-2:]), ("a[::2]", va[::2]),
    ("a.x", va[0::2]), ("a.y - b.y", va[1::2] - vb[1::2]), ("(a + b)[1:3]", (va + vb)[1:3]),
    ("1e-1 * a", 0.1 * va), ("-(a + b)", -(va + vb)),
])
def test_values(text, expected):
    assert evaluate(parse(text), ENV.__getitem__).value(chi) == pytest.approx(expected)


@pytest.mark.parametrize("text, column, words", [
    ("a * b", 3, "number"), ("a +", 4, "end"), ("a $ b", 3, "$"), ("a[", 3, "end"), ("a.z", 3, ".z"),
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
