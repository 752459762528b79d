"""JSON Schemas of the spec kinds and of the log messages, generated from the pydantic models
into ``schemas/`` (for editors: ``# yaml-language-server: $schema=../../schemas/mpc.schema.json``;
for readers of the MCAP logs: the ``/hmt/*`` channels carry the same schemas)."""

from __future__ import annotations

import json
from pathlib import Path

from .pepper import PepperMpcSpec, PepperScenarioSpec, WheeledRobotSpec
from .problem import ProblemSpec
from .walking import MpcSpec, RobotSpec, ScenarioSpec

DRAFT = "https://json-schema.org/draft/2020-12/schema"

#: schema file stem -> the model of a spec kind (Pepper's kinds share ``kind`` with walking's
#: and differ by their content: a robot with ``base``, a controller with a two_point_mass model)
SPEC_KINDS = {"problem": ProblemSpec, "robot": RobotSpec, "mpc": MpcSpec, "scenario": ScenarioSpec,
              "pepper-robot": WheeledRobotSpec, "pepper-mpc": PepperMpcSpec, "pepper-scenario": PepperScenarioSpec}
_CONTROLLERS = ("mpc", "pepper-mpc")


def schema_stem(data: dict) -> str:
    """The schema (file stem) of a spec document: Pepper's robot has a ``base``, its
    controller a ``two_point_mass`` model, its scenario a ``motion``."""
    kind = data.get("kind")
    pepper = ("base" in data if kind == "robot" else
              isinstance(data.get("model"), dict) and data["model"].get("type") == "two_point_mass" if kind == "mpc" else
              "motion" in data if kind == "scenario" else False)
    return f"pepper-{kind}" if pepper else str(kind)


def _mpc_schema(model) -> dict:
    """A controller that ``extends`` another needs only what it changes."""
    schema = model.model_json_schema(mode="validation")
    required = schema.pop("required")
    schema["properties"]["extends"] = {"type": "string", "description": "a kind: mpc file (relative to this one) whose values this file changes; tasks merge by name"}
    schema["if"] = {"required": ["extends"]}
    schema["then"] = {"required": ["kind", "extends"]}
    schema["else"] = {"required": required}
    return schema


def spec_schema(kind: str) -> dict:
    model = SPEC_KINDS[kind]
    schema = _mpc_schema(model) if kind in _CONTROLLERS else model.model_json_schema(mode="validation")
    return {"$schema": DRAFT, **schema}


def schema_documents() -> dict[str, str]:
    """File name -> byte-stable schema text."""
    from ..log import pepper_messages, walking_messages

    docs = {f"{kind}.schema.json": spec_schema(kind) for kind in SPEC_KINDS}
    for family, channels in (("", walking_messages.CHANNELS), ("pepper-", pepper_messages.CHANNELS)):
        for topic, model in channels.items():
            if family and model is walking_messages.CHANNELS.get(topic):
                continue  # shared with walking (/hmt/run)
            name = topic.strip("/").replace("/", "-").replace("hmt-", f"hmt-{family}", 1)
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
