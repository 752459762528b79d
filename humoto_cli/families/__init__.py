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


def with_variants(source: Path, overrides: list[str]) -> tuple[Family, Path, list[str]]:
    """What ``hmt analyze`` runs: a scenario, or a controller (``kind: mpc``) run on its
    family's analysis scenario; the family must have model variants (else a SpecError)."""
    from ..errors import SpecError
    from ..paths import resolve_spec
    from ..spec.documents import model_type
    from ..spec.yaml_loader import load_file

    doc = load_file(source)
    if isinstance(doc.data, dict) and doc.data.get("kind") == "mpc":
        fam = for_model_type(model_type(doc))
        if fam is not None and fam.analysis_scenario:
            return fam, resolve_spec(fam.analysis_scenario), [f"controller={Path(source).resolve()}"] + list(overrides)
        controller = doc
    else:
        controller = load_documents(source, overrides).controller
        fam = for_model_type(model_type(controller))
        if fam is not None and fam.variants[0]:
            return fam, Path(source), list(overrides)
    name = fam.name if fam is not None else "this"
    raise SpecError([controller.error(("model",), f"analyze compares model variants: the {name} family has none "
                                      f"(families with variants: {', '.join(f.name for f in families() if f.variants[0])})")])


def load_documents(source: str | Path, overrides: list[str] | None = None):
    """The documents of a scenario (:func:`humoto_cli.spec.documents.load_documents`), with a
    robot where the controller's family has robots."""
    from ..spec import documents

    return documents.load_documents(source, overrides, needs_robot=lambda t: getattr(for_model_type(t), "needs_robot", True))


def load_scenario(source: str | Path, overrides: list[str] | None = None) -> Scenario:
    """Load, override, validate and compile any ``kind: scenario``: its controller's
    ``model.type`` picks the family (raises :class:`~humoto_cli.errors.SpecError`)."""
    from ..errors import SpecError
    from ..spec.documents import model_type
    from .disturbances import compile_disturbances

    docs = load_documents(source, overrides)
    kind = model_type(docs.controller)
    fam = for_model_type(kind)
    if fam is None:
        path = ("model", "type") if kind is not None else ("model",)
        raise SpecError([docs.controller.error(path, f"unknown model type {kind!r} (known: {', '.join(model_types())})",
                                               prefer_key=kind is None)])
    scenario = fam.compile(docs)
    if scenario.max_steps == 0:
        raise SpecError([docs.scenario.error(("duration",), f"the run would have no control step: its duration is shorter "
                                             f"than one control period (T_s = {scenario.control_period:g} s)", prefer_key=False)])
    scenario.disturbances = compile_disturbances(scenario, _plant(fam, source, overrides) if scenario.spec.plant else None)
    return scenario


def _plant(fam: Family, source, overrides) -> Scenario:
    """The simulated robot: the documents compiled again with the scenario's ``plant`` keys."""
    from ..spec.documents import apply_scenario_keys

    docs = load_documents(source, overrides)
    apply_scenario_keys(docs, ("plant",))
    return fam.compile(docs)
