"""JSON Schemas of the spec kinds and of the log messages, generated from the pydantic models
into ``schemas/`` (for editors: ``# yaml-language-server: $schema=../../schemas/mpc.schema.json``;
for readers of the MCAP logs: the ``/hmt/*`` channels carry the same schemas)."""

from __future__ import annotations

import json
from pathlib import Path

from .problem import ProblemSpec
from .walking import MpcSpec, RobotSpec, ScenarioSpec

DRAFT = "https://json-schema.org/draft/2020-12/schema"

#: spec kind -> its model
SPEC_KINDS = {"problem": ProblemSpec, "robot": RobotSpec, "mpc": MpcSpec, "scenario": ScenarioSpec}


def _mpc_schema() -> dict:
    """A controller that ``extends`` another needs only what it changes."""
    schema = MpcSpec.model_json_schema(mode="validation")
    required = schema.pop("required")
    schema["properties"]["extends"] = {"type": "string", "description": "a kind: mpc file (relative to this one) whose values this file changes; tasks merge by name"}
    schema["if"] = {"required": ["extends"]}
    schema["then"] = {"required": ["kind", "extends"]}
    schema["else"] = {"required": required}
    return schema


def spec_schema(kind: str) -> dict:
    schema = _mpc_schema() if kind == "mpc" else SPEC_KINDS[kind].model_json_schema(mode="validation")
    return {"$schema": DRAFT, **schema}


def schema_documents() -> dict[str, str]:
    """File name -> byte-stable schema text."""
    from ..log.walking_messages import CHANNELS

    docs = {f"{kind}.schema.json": spec_schema(kind) for kind in SPEC_KINDS}
    for topic, model in CHANNELS.items():
        name = topic.strip("/").replace("/", "-")
        docs[f"{name}.schema.json"] = {"$schema": DRAFT, **model.model_json_schema()}
    return {name: json.dumps(schema, indent=2, sort_keys=True) + "\n" for name, schema in docs.items()}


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
