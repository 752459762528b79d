"""A compiled controller: the tasks of a ``kind: mpc`` spec as functions of one control
step's named expressions, and the hierarchy they form.

A task's rows are ``gain * (lower - m) <= gain * M chi <= gain * (upper - m)`` for an
expression ``M chi + m``: bounds (a region of the model or numbers) or an equality with a
target (``equals`` / ``track``).  The gain scales the rows, so the squared norm of the task's
violation is weighted by gain²; a hierarchy entry's ``weight`` multiplies that again.
Targets and bounds are a number (every row), an [x, y] pair (every pair of rows) or one value
per row.

A step (the walking model's or Pepper's) offers ``expressions`` (name -> :class:`Affine`),
``regions`` (name -> per-row lower and upper bounds), ``references`` (name -> per-row
values) and ``variables`` (name -> size, in the order of the decision vector).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..core.hierarchy import Activation, ActiveSet, Hierarchy
from ..core.task import Level, Task, WeightedTask
from ..models.affine import Affine
from ..spec.expressions import Node, evaluate


@dataclass(frozen=True)
class SolverSettings:
    """How every control step is solved: method, backend, early termination (iterations per
    backend call, seconds per solve) and what it starts from (``solution_and_active_set``,
    ``solution``, ``active_set`` or ``none``, see :func:`hot_start`)."""

    method: str = "lexicographic"
    backend: str = "daqp"
    max_iterations: int | None = None
    time_limit: float | None = None
    hot_start: str = "solution_and_active_set"

    @classmethod
    def of(cls, spec) -> SolverSettings:
        """From a controller's ``solver`` spec."""
        return cls(spec.method, spec.backend, spec.max_iterations, spec.time_limit, spec.hot_start)


class NonFiniteData(RuntimeError):
    """The state or a task of a step is not finite (a diverging model, an absurd gain)."""


def per_row(value, rows: int) -> np.ndarray:
    """A number, an [x, y] pair or one value per row."""
    v = np.asarray(value, dtype=float)
    if v.ndim == 0:
        return np.full(rows, float(v))
    if v.size == rows:
        return v
    if v.size == 2 and rows % 2 == 0:
        return np.tile(v, rows // 2)
    raise ValueError(f"expected a number, an [x, y] pair or {rows} values, got {v.size} values")


@dataclass(frozen=True)
class TaskProgram:
    name: str
    expression: Node
    kind: str  # "within" | "bounds" | "target"
    gain: float
    region: str | None = None
    lower: object = None
    upper: object = None
    target: object = None  # number, list, or a reference name

    def rows(self, step, expressions) -> tuple[Affine, Task]:
        e = evaluate(self.expression, expressions)
        n = e.size
        if self.kind == "within":
            lo, hi = step.regions[self.region]
            if lo.size != n:
                raise ValueError(f"region '{self.region}' has {lo.size} rows, the expression {n}")
        elif self.kind == "bounds":
            lo = per_row(-np.inf if self.lower is None else self.lower, n)
            hi = per_row(np.inf if self.upper is None else self.upper, n)
        else:
            t = step.references[self.target] if isinstance(self.target, str) else self.target
            lo = hi = per_row(t, n)
            if lo.size != n:
                raise ValueError(f"reference '{self.target}' has {lo.size} rows, the expression {n}")
        g = self.gain
        return e, Task(self.name, g * e.M, g * (lo - e.m), g * (hi - e.m))


@dataclass(frozen=True)
class Program:
    """The spec's expressions, tasks and levels ``[(task, weight), ...]``."""

    definitions: dict[str, Node]
    tasks: dict[str, TaskProgram]
    levels: list[list[tuple[str, float]]]

    def expressions(self, step):
        cache: dict[str, Affine] = {}

        def lookup(name: str) -> Affine:
            if name in step.expressions:
                return step.expressions[name]
            if name not in cache:
                cache[name] = evaluate(self.definitions[name], lookup)
            return cache[name]

        return lookup

    def hierarchy(self, step) -> tuple[Hierarchy, dict[str, str]]:
        """The hierarchy of one step and the row group of each task (for shifting)."""
        lookup = self.expressions(step)
        built = {name: t.rows(step, lookup) for name, t in self.tasks.items()}
        levels = [Level(tuple(WeightedTask(built[name][1], w) for name, w in lv)) for lv in self.levels]
        groups = {name: e.rows for name, (e, _) in built.items()}
        return Hierarchy(dict(step.variables), levels), groups


def hot_start(mode: str, shifted_solution: Callable[[], np.ndarray], old_active: ActiveSet, groups: dict[str, str],
              hierarchy: Hierarchy) -> tuple[np.ndarray | None, ActiveSet | None]:
    """The guesses of a control step from the previous one's answer, as ``mode`` asks
    (``solution_and_active_set``, ``solution``, ``active_set`` or ``none``): the solution
    shifted by one interval (``shifted_solution``, the model's) and the active set."""
    guess = shifted_solution() if mode in ("solution_and_active_set", "solution") else None
    active = None
    if mode in ("solution_and_active_set", "active_set"):
        active = shift_active_set(old_active, groups, {t.task.name: t.task.n_rows for t in hierarchy.tasks()})
    return guess, active


def shift_active_set(old: ActiveSet, groups: dict[str, str], sizes: dict[str, int]) -> ActiveSet:
    """The previous active set shifted like the solution: interval rows by one interval
    (2 rows, new rows inactive), step rows by one footstep when a footstep was made."""
    out: ActiveSet = {}
    for name, rows in sizes.items():
        prev = old.get(name)
        if prev is None:
            continue
        if groups[name] == "interval" and len(prev) == rows:
            acts = prev[2:] + [Activation.INACTIVE] * 2
        elif groups[name] == "step" and len(prev) > rows:
            acts = prev[len(prev) - rows:]
        elif len(prev) <= rows:
            acts = prev + [Activation.INACTIVE] * (rows - len(prev))
        else:
            continue
        out[name] = acts  # equality rows are always active: their guess is not used
    return out
