"""JSON Schemas of the spec kinds and of the log messages, generated from the pydantic models
of ``kind: problem`` and of every registered family into ``schemas/`` (for editors:
``# yaml-language-server: $schema=../../schemas/mpc.schema.json``; for readers of the MCAP
logs: the ``/hmt/*`` channels carry the same schemas)."""

from __future__ import annotations

import json
from pathlib import Path

from .families import families
from .log.messages import RunStatus
from .spec.problem import ProblemSpec
from .sweep.spec import SweepSpec

DRAFT = "https://json-schema.org/draft/2020-12/schema"


def spec_kinds() -> dict[str, type]:
    """Schema file stem -> the model of a spec kind (the families' kinds share ``kind`` and
    differ by their content, see :meth:`~humoto_cli.families.base.Family.schema_stem`)."""
    kinds = {"problem": ProblemSpec, "sweep": SweepSpec}
    for fam in families():
        kinds.update(fam.spec_models())
    return kinds


def schema_stem(data: dict) -> str:
    """The schema (file stem) of a spec document: the first family that claims it, else its kind."""
    kind = data.get("kind")
    return next((stem for fam in families() if (stem := fam.schema_stem(kind, data)) is not None), str(kind))


def _mpc_schema(model) -> dict:
    """A controller that ``extends`` another needs only what it changes."""
    schema = model.model_json_schema(mode="validation")
    required = schema.pop("required")
    schema["properties"]["extends"] = {"type": "string", "description": "a kind: mpc file (relative to this one) whose values this file changes; tasks merge by name"}
    schema["if"] = {"required": ["extends"]}
    schema["then"] = {"required": ["kind", "extends"]}
    schema["else"] = {"required": required}
    return schema


def spec_schema(stem: str, model: type) -> dict:
    """A controller (``mpc`` in its stem) may ``extends`` another and then needs only what it changes."""
    schema = _mpc_schema(model) if stem.endswith("mpc") else model.model_json_schema(mode="validation")
    return {"$schema": DRAFT, **schema}


def _message_schema(model: type) -> dict:
    return {"$schema": DRAFT, **model.model_json_schema()}


def schema_documents() -> dict[str, str]:
    """File name -> byte-stable schema text: the spec kinds, every family's channels
    (``hmt-PREFIX-state`` with the family's
    :attr:`~humoto_cli.families.base.Family.schema_prefix`) and ``/hmt/run``."""
    docs = {f"{stem}.schema.json": spec_schema(stem, model) for stem, model in spec_kinds().items()}
    for fam in families():
        for topic, model in fam.channels().items():
            name = topic.strip("/").replace("/", "-").replace("hmt-", f"hmt-{fam.schema_prefix}", 1)
            docs[f"{name}.schema.json"] = _message_schema(model)
    docs["hmt-run.schema.json"] = _message_schema(RunStatus)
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
