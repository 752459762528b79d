"""The registry of model families: name -> the module that provides ``FAMILY``.

Adding a family is its folder under ``humoto_cli/families/`` and one line here.  Modules are
imported when a family is first asked for, so that start-up imports none of them.
"""

from __future__ import annotations

import importlib
from functools import cache
from pathlib import Path

from .base import Family, Scenario

REGISTRY: dict[str, str] = {
    "walking": "humoto_cli.families.walking",  # WPG v.04 and v.03 (point-mass models, footsteps)
    "pepper": "humoto_cli.families.pepper",  # the two-point-mass MPC of a wheeled humanoid
    "linear": "humoto_cli.families.linear",  # a linear system written in YAML
}


@cache
def family(name: str) -> Family:
    """The family registered as ``name``."""
    return importlib.import_module(REGISTRY[name]).FAMILY


def families() -> list[Family]:
    return [family(name) for name in REGISTRY]


def for_model_type(model_type: object) -> Family | None:
    """The family that compiles controllers of ``model.type: model_type``."""
    return next((f for f in families() if model_type in f.model_types), None)


def model_types() -> list[str]:
    return [t for f in families() for t in f.model_types]


def load_scenario(source: str | Path, overrides: list[str] | None = None) -> Scenario:
    """Load, override, validate and compile any ``kind: scenario``: its controller's
    ``model.type`` picks the family (raises :class:`~humoto_cli.errors.SpecError`)."""
    from ..errors import SpecError
    from ..spec.documents import load_documents, model_type

    docs = load_documents(source, overrides, needs_robot=lambda t: getattr(for_model_type(t), "needs_robot", True))
    kind = model_type(docs.controller)
    fam = for_model_type(kind)
    if fam is None:
        path = ("model", "type") if kind is not None else ("model",)
        raise SpecError([docs.controller.error(path, f"unknown model type {kind!r} (known: {', '.join(model_types())})",
                                               prefer_key=kind is None)])
    return fam.compile(docs)
