"""User-facing errors and the CLI's exit codes (design.md)."""

from __future__ import annotations

import enum
from dataclasses import dataclass


class ExitCode(enum.IntEnum):
    OK = 0
    INVALID_INPUT = 1  # the message names file:line:column and the path in the document
    USAGE = 2  # typer's own
    NOT_SOLVED = 3  # a run not completed: fell, diverged (non-finite data), infeasible hard level, solver failure
    SCHEMA_STALE = 4
    INTERRUPTED = 130


@dataclass(frozen=True)
class Diagnostic:
    mark: object  # a spec.yaml_loader.Mark (or anything that prints as file:line:column)
    path: str  # dotted path in the document, e.g. tasks.track.equals
    message: str

    def __str__(self) -> str:
        return f"{self.mark}: {self.path}: {self.message}" if self.path else f"{self.mark}: {self.message}"


class SpecError(Exception):
    """Invalid input: one or more diagnostics with their locations (exit code 1)."""

    def __init__(self, diagnostics: list[Diagnostic]) -> None:
        self.diagnostics = diagnostics
        super().__init__("\n".join(str(d) for d in diagnostics))


class SettingError(ValueError):
    """An environment variable hmt reads (``HMT_BLAS_THREADS``) has a value it cannot use
    (exit code 2, as for a wrong option)."""


class NonFiniteData(RuntimeError):
    """The state or a task of a control step is not finite (a diverging model, an absurd
    gain): the run stops there (exit code 3)."""
