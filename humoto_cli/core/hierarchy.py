"""Hierarchies of levels (manual Part I, 2.3) and their solutions.

Level ``i`` is infinitely more important than level ``i + 1``: the lexicographic solution
minimises the objective of level ``i + 1`` without increasing the optimum of any level
``<= i``.  A :class:`Hierarchy` is the solver-independent object that every solver consumes.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from .task import Level, Task, WeightedTask, violation


class Activation(str, enum.Enum):
    """Per-row activation of a task at a solution (an active set, manual 2.5.1)."""

    INACTIVE = "inactive"
    LOWER = "lower"  # at (or below) the lower bound
    UPPER = "upper"  # at (or above) the upper bound
    EQUALITY = "equality"  # an equality row


class Status(str, enum.Enum):
    """How a solve ended.  Only ``optimal`` is a certified answer."""

    OPTIMAL = "optimal"  # solved, every level certified to the solver's tolerances
    UNCERTIFIED = "uncertified"  # solved, but a level's answer carries no KKT certificate
    INFEASIBLE = "infeasible"  # method ``qp`` only: the hard level cannot be satisfied
    MAX_ITERATIONS = "max_iterations"
    TIME_LIMIT = "time_limit"
    FAILED = "failed"


#: An active set: task name -> one activation per row.
ActiveSet = dict[str, list[Activation]]


@dataclass(frozen=True)
class Hierarchy:
    """Named variables (``chi`` is their concatenation) and levels, highest priority first."""

    variables: Mapping[str, int]
    levels: Sequence[Level]

    def __post_init__(self) -> None:
        object.__setattr__(self, "variables", dict(self.variables))
        object.__setattr__(self, "levels", tuple(lv if isinstance(lv, Level) else Level(tuple(lv)) for lv in self.levels))
        n = self.n
        seen: set[str] = set()
        for lv in self.levels:
            for e in lv.entries:
                if e.task.n_vars != n:
                    raise ValueError(f"task {e.task.name!r} has {e.task.n_vars} columns, the hierarchy has {n} variables")
                if e.task.name in seen:
                    raise ValueError(f"task {e.task.name!r} is used twice")
                seen.add(e.task.name)

    @property
    def n(self) -> int:
        return int(sum(self.variables.values()))

    def slices(self) -> dict[str, slice]:
        """Where each variable sits in ``chi``."""
        out, offset = {}, 0
        for name, size in self.variables.items():
            out[name] = slice(offset, offset + size)
            offset += size
        return out

    def tasks(self) -> list[WeightedTask]:
        return [e for lv in self.levels for e in lv.entries]

    def split(self, chi: np.ndarray) -> dict[str, np.ndarray]:
        """``chi`` as a dict of named variables."""
        return {name: chi[s] for name, s in self.slices().items()}

    def active_set(self, chi: np.ndarray, tol: float) -> ActiveSet:
        """The activation of every row at ``chi``, with a tolerance (not exact comparisons).

        A row is ``lower`` when ``r <= lower + tol*(1 + |lower|)`` (this includes violated
        lower bounds), ``upper`` likewise, ``equality`` when ``lower == upper``.
        """
        out: ActiveSet = {}
        codes = (Activation.INACTIVE, Activation.LOWER, Activation.UPPER, Activation.EQUALITY)
        for level in self.levels:
            M, lo, hi, _ = level.stacked
            r = M @ chi
            with np.errstate(invalid="ignore"):
                at_lo = np.isfinite(lo) & (r <= lo + tol * (1 + np.abs(lo)))
                at_hi = np.isfinite(hi) & (r >= hi - tol * (1 + np.abs(hi)))
            acts = np.where(lo == hi, 3, np.where(at_lo, 1, np.where(at_hi, 2, 0))).tolist()
            for e, rows in level.task_slices:
                out[e.task.name] = [codes[a] for a in acts[rows]]
        return out

    @classmethod
    def build(cls, variables: Mapping[str, int], levels: Sequence[Sequence[Task | WeightedTask | tuple[Task, float]]]) -> Hierarchy:
        """Convenience: levels as lists of tasks, ``(task, weight)`` pairs or weighted tasks."""
        lvls = []
        for lv in levels:
            entries = []
            for e in lv:
                if isinstance(e, tuple):
                    e = WeightedTask(e[0], float(e[1]))
                entries.append(e)
            lvls.append(Level(tuple(entries)))
        return cls(variables, lvls)

    @classmethod
    def trusted(cls, variables: dict[str, int], levels: tuple[Level, ...]) -> Hierarchy:
        """A hierarchy whose levels are known to fit ``variables`` (every task has ``n``
        columns, none is used twice: checked where they were compiled): no checks, no copies."""
        h = object.__new__(cls)
        h.__dict__.update(variables=variables, levels=levels)
        return h


@dataclass
class TaskResult:
    violation: np.ndarray
    weight: float

    @property
    def norm(self) -> float:
        return float(np.linalg.norm(self.violation))


@dataclass
class LevelResult:
    objective: float
    tasks: dict[str, TaskResult]


@dataclass
class Solution:
    """What a solver returns: ``chi``, per-level objectives and per-task violations.

    ``certified`` is true exactly when ``status`` is ``optimal``: every level's answer is
    exact by construction or carries a KKT certificate, to the solver's tolerances
    (:class:`humoto_cli.solvers.tolerances.Tolerances`).  ``uncertified_reason`` says why
    not otherwise.  ``widening`` is the largest relative widening of the retained rows of
    higher levels that a backend needed (0 when none; the higher levels then hold to
    within ``2 widening (1 + |b|)``).  ``warnings`` are things the caller should know even
    about a certified answer (weights beyond double precision, a widening)."""

    chi: np.ndarray
    status: Status
    levels: list[LevelResult]
    active_set: ActiveSet
    variables: dict[str, np.ndarray]
    method: str
    backend: str
    time_s: float  # wall time of the whole solve (formulation + backend calls)
    backend_time_s: float  # wall time of the backend calls alone
    iterations: int
    message: str = ""
    uncertified_reason: str = ""
    widening: float = 0.0
    warnings: list[str] = field(default_factory=list)

    @property
    def certified(self) -> bool:
        return self.status == Status.OPTIMAL

    @property
    def objectives(self) -> list[float]:
        return [lv.objective for lv in self.levels]

    @classmethod
    def evaluate(cls, hierarchy: Hierarchy, chi: np.ndarray, status: Status, *, active_tol: float, **info) -> Solution:
        """Violations, objectives and the active set (within ``active_tol``, see
        :meth:`Hierarchy.active_set`) of ``hierarchy`` at ``chi``."""
        levels = []
        for lv in hierarchy.levels:  # one product per level, split into its tasks
            M, lo, hi, w = lv.stacked
            v = violation(M @ chi, lo, hi)
            tasks = {e.task.name: TaskResult(v[rows], e.weight) for e, rows in lv.task_slices}
            levels.append(LevelResult(float(w @ (v * v)), tasks))
        return cls(
            chi=chi,
            status=status,
            levels=levels,
            active_set=hierarchy.active_set(chi, active_tol),
            variables=hierarchy.split(chi),
            **info,
        )

    def to_json(self) -> dict:
        """The ``hmt solve --json`` document (design.md)."""
        return {
            "status": self.status.value,
            "variables": {k: v.tolist() for k, v in self.variables.items()},
            "levels": [
                {
                    "objective": lv.objective,
                    "tasks": {k: {"violation": t.violation.tolist(), "norm": t.norm} for k, t in lv.tasks.items()},
                }
                for lv in self.levels
            ],
            "solver": {
                "method": self.method,
                "backend": self.backend,
                "time_s": self.time_s,
                "backend_time_s": self.backend_time_s,
                "iterations": self.iterations,
                "certified": self.certified,
                **({"uncertified_reason": self.uncertified_reason} if self.uncertified_reason else {}),
                "widening": self.widening,
                "warnings": list(self.warnings),
                **({"message": self.message} if self.message else {}),
            },
            "active_set": {k: [a.value for a in v] for k, v in self.active_set.items()},
        }
