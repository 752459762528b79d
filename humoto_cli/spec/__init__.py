"""Loading specs: YAML with marks -> overrides -> pydantic -> semantic checks.

The ``kind: problem`` models (:mod:`.problem`) are imported when a problem is loaded: a
scenario's load needs none of them.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import SpecError
from .overrides import apply_overrides
from .validation import validate
from .yaml_loader import Document, load_file, load_text

if TYPE_CHECKING:
    from ..core.hierarchy import Hierarchy
    from .problem import ProblemSpec

KINDS = ("problem",)


def load_problem(source: str | Path | Document, overrides: list[str] | None = None) -> tuple[ProblemSpec, Hierarchy]:
    """Read a ``kind: problem`` spec (a path or a loaded document), apply ``--set``
    overrides, validate and compile it.  Raises :class:`SpecError` with located messages."""
    doc = source if isinstance(source, Document) else load_file(source)
    apply_overrides(doc, overrides or [])
    if not isinstance(doc.data, dict):
        raise SpecError([doc.error((), "expected a mapping with 'kind: problem'")])
    kind = doc.data.get("kind")
    if kind in ("mpc", "scenario", "robot"):
        raise SpecError([doc.error(("kind",), f"a kind: {kind} spec is not a one-shot problem: run a scenario with "
                                   "`hmt simulate` (see `hmt list`)", prefer_key=False)])
    if kind != "problem":
        known = ", ".join(KINDS)
        raise SpecError([doc.error(("kind",), f"unknown or missing kind {kind!r} (known: {known})", prefer_key=False)])
    from .problem import ProblemSpec, check, compile_problem

    spec = validate(ProblemSpec, doc)
    check(spec, doc)
    return spec, compile_problem(spec)


def problem_from_text(text: str, source: str = "<string>", overrides: list[str] | None = None) -> tuple[ProblemSpec, Hierarchy]:
    """:func:`load_problem` for YAML text (notebooks, tests)."""
    return load_problem(load_text(text, source), overrides)


def __getattr__(name: str):
    if name == "ProblemSpec":
        from .problem import ProblemSpec

        return ProblemSpec
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["Document", "ProblemSpec", "SpecError", "load_problem", "problem_from_text"]
