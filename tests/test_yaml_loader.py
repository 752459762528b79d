"""The YAML loader: YAML 1.2 scalars, duplicate keys, and source marks."""

import math

import pytest

from humoto_cli.errors import SpecError
from humoto_cli.spec.yaml_loader import load_text


@pytest.mark.parametrize("text,value", [
    ("1e-3", 1e-3), ("-2.5E+2", -250.0), (".inf", math.inf), ("-.inf", -math.inf), ("017", 17), ("0o17", 15),
    ("0x1F", 31), ("no", "no"), ("on", "on"), ("yes", "yes"), ("true", True), ("False", False), ("~", None),
    ("'1e-3'", "1e-3"), ("1_000", "1_000"),
])
def test_scalars_resolve_as_yaml_1_2(text, value):
    assert load_text(f"a: {text}", "t.yaml").data == {"a": value}


def test_nan_is_a_float():
    assert math.isnan(load_text("a: .nan", "t.yaml").data["a"])


def test_duplicate_key_names_both_lines():
    with pytest.raises(SpecError) as e:
        load_text("a: 1\nb:\n  c: 1\n  c: 2\n", "t.yaml")
    assert str(e.value) == "t.yaml:4:3: b.c: duplicate key (first at line 3)"


def test_syntax_error_has_a_location():
    with pytest.raises(SpecError) as e:
        load_text("a: [1, 2\nb: 3\n", "t.yaml")
    assert str(e.value).startswith("t.yaml:2:")
    assert "YAML syntax error" in str(e.value)


def test_marks_of_keys_values_and_items():
    doc = load_text("tasks:\n  t:\n    equals: [1, 2]\n", "t.yaml")
    assert str(doc.mark(("tasks", "t", "equals"))) == "t.yaml:3:5"
    assert str(doc.mark(("tasks", "t", "equals", 1), prefer_key=False)) == "t.yaml:3:17"


def test_merge_keys_work():
    doc = load_text("base: &b {x: 1}\nderived:\n  <<: *b\n  y: 2\n", "t.yaml")
    assert doc.data["derived"] == {"x": 1, "y": 2}
