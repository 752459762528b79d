"""User-facing errors and the CLI's exit codes (design.md)."""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .spec.yaml_loader import Mark


class ExitCode(enum.IntEnum):
    OK = 0
    INVALID_INPUT = 1  # the message names file:line:column and the path in the document
    USAGE = 2  # typer's own
    NOT_SOLVED = 3  # infeasible hard level, solver failure, early termination, non-finite data
    SCHEMA_STALE = 4
    INTERRUPTED = 130


@dataclass(frozen=True)
class Diagnostic:
    mark: "Mark"
    path: str  # dotted path in the document, e.g. tasks.track.equals
    message: str

    def __str__(self) -> str:
        return f"{self.mark}: {self.path}: {self.message}" if self.path else f"{self.mark}: {self.message}"


class SpecError(Exception):
    """Invalid input: one or more diagnostics with their locations (exit code 1)."""

    def __init__(self, diagnostics: list[Diagnostic]) -> None:
        self.diagnostics = diagnostics
        super().__init__("\n".join(str(d) for d in diagnostics))
