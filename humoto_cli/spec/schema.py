"""JSON Schemas of the spec kinds, generated from the pydantic models into ``schemas/``
(for editors: ``# yaml-language-server: $schema=../../schemas/problem.schema.json``)."""

from __future__ import annotations

import json
from pathlib import Path

from .problem import ProblemSpec

DRAFT = "https://json-schema.org/draft/2020-12/schema"


def schema_documents() -> dict[str, str]:
    """File name -> byte-stable schema text."""
    schema = {"$schema": DRAFT, **ProblemSpec.model_json_schema(mode="validation")}
    return {"problem.schema.json": json.dumps(schema, indent=2, sort_keys=True) + "\n"}


def stale_schemas(directory: Path) -> list[str]:
    """Names of the schema files in ``directory`` that are missing or differ."""
    out = []
    for name, text in schema_documents().items():
        path = directory / name
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            out.append(name)
    return out


def write_schemas(directory: Path) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in schema_documents().items():
        path = directory / name
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)  # never a half-written schema
        written.append(path)
    return written
