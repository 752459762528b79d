"""Shipped JSON Schemas are generated from the models and must not be stale."""

import json
from pathlib import Path

import jsonschema
import pytest

from cli_helpers import hmt
from humoto_cli.paths import schemas_dir, specs_dir
from humoto_cli.schemas import schema_documents, schema_stem
from humoto_cli.spec.yaml_loader import load_file

ROOT = Path(__file__).resolve().parent.parent


def test_shipped_schemas_are_up_to_date():
    for name, text in schema_documents().items():
        assert (schemas_dir() / name).read_text() == text, f"schemas/{name} is stale: run `hmt schema`"


def test_schema_check_exits_4_when_stale(tmp_path):
    assert hmt("schema", "--dir", str(tmp_path)).exit_code == 0
    assert hmt("schema", "--check", "--dir", str(tmp_path)).exit_code == 0
    (tmp_path / "problem.schema.json").write_text("{}\n")
    r = hmt("schema", "--check", "--dir", str(tmp_path))
    assert r.exit_code == 4 and "problem.schema.json" in r.stderr
    assert hmt("schema", "--check", "--dir", str(tmp_path / "missing")).exit_code == 4


def test_schema_is_valid_draft_2020_12():
    schema = json.loads(schema_documents()["problem.schema.json"])
    jsonschema.Draft202012Validator.check_schema(schema)


@pytest.mark.parametrize("path", sorted((ROOT / "examples").glob("*.yaml")) + sorted(specs_dir().rglob("*.yaml")), ids=str)
def test_examples_and_specs_validate_against_the_schema(path):
    data = load_file(path).data
    schema = json.loads(schema_documents()[f"{schema_stem(data)}.schema.json"])
    jsonschema.Draft202012Validator(schema).validate(data)


def test_all_schemas_are_valid_draft_2020_12():
    for name, text in schema_documents().items():
        jsonschema.Draft202012Validator.check_schema(json.loads(text))


def test_schema_rejects_what_the_models_reject():
    schema = json.loads(schema_documents()["problem.schema.json"])
    bad = {"kind": "problem", "variables": {"x": 1}, "tasks": {"t": {"terms": {"x": [[1]]}, "equals": 0, "extra": 1}},
           "hierarchy": [["t"]]}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.Draft202012Validator(schema).validate(bad)
