"""Loading any ``kind: scenario``: the controller's ``model.type`` picks the family that
validates and compiles the documents (``point_mass``: walking, WPG v.04;
``two_point_mass``: Pepper)."""

from __future__ import annotations

from pathlib import Path

from .documents import load_documents, model_type


def load_scenario(source: str | Path, overrides: list[str] | None = None):
    """The compiled scenario (a walking or a Pepper one; raises :class:`SpecError`)."""
    docs = load_documents(source, overrides)
    if model_type(docs.controller) == "two_point_mass":
        from .pepper_compile import compile_scenario
    else:
        from .walking_compile import compile_scenario
    return compile_scenario(docs)
