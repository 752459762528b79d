"""Hierarchies of levels (manual Part I, 2.3) and their solutions.

Level ``i`` is infinitely more important than level ``i + 1``: the lexicographic solution
minimises the objective of level ``i + 1`` without increasing the optimum of any level
``<= i``.  A :class:`Hierarchy` is the solver-independent object that every solver consumes.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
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

        A row is ``lower`` when ``r - lower <= tol*(1 + |lower|)`` (this includes violated
        lower bounds), else ``upper`` when ``upper - r <= tol*(1 + |upper|)``, ``equality``
        when ``lower == upper`` (:func:`level_codes`).
        """
        out: ActiveSet = {}
        for level in self.levels:
            level_activations(level, level.stacked[0] @ chi, tol, out)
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




#: Activation codes of :attr:`Solution.active_codes` (and accepted in an active-set guess):
#: the solvers' QP convention
CODE_LOWER, CODE_INACTIVE, CODE_UPPER, CODE_EQUALITY = -1, 0, 1, 2
_ACTIVATION_OF_CODE = {CODE_LOWER: Activation.LOWER, CODE_INACTIVE: Activation.INACTIVE,
                       CODE_UPPER: Activation.UPPER, CODE_EQUALITY: Activation.EQUALITY}


def level_codes(level: Level, row_values, tol: float) -> np.ndarray:
    """The activation codes (``CODE_*``) of the rows of ``level`` at row values ``r``
    (``row_values()``, called only when the level has inequality rows): ``lower`` when
    ``r - lower <= tol (1 + |lower|)``, ``upper`` likewise, ``equality`` when ``lower ==
    upper`` (see :meth:`Hierarchy.active_set`)."""
    _, lo, hi, _ = level.stacked
    if level.equalities:
        return np.full(lo.size, CODE_EQUALITY, dtype=np.int8)
    eq = lo == hi
    r = row_values()
    # (r - lo and hi - r are +inf, never NaN, at an infinite bound; the isfinite masks drop those)
    codes = np.zeros(lo.size, dtype=np.int8)
    codes[np.isfinite(hi) & (hi - r <= tol * (1 + np.abs(hi)))] = CODE_UPPER
    codes[np.isfinite(lo) & (r - lo <= tol * (1 + np.abs(lo)))] = CODE_LOWER
    codes[eq] = CODE_EQUALITY
    return codes


def level_activations(level: Level, r: np.ndarray, tol: float, out: ActiveSet) -> None:
    """The activation of the rows of ``level`` at row values ``r = M chi`` into ``out``: its
    :func:`level_codes` as :class:`Activation` (see :meth:`Hierarchy.active_set`)."""
    acts = level_codes(level, lambda: r, tol).tolist()
    for e, rows in level.task_slices:
        out[e.task.name] = [_ACTIVATION_OF_CODE[a] for a in acts[rows]]


class Solution:
    """What a solver returns: ``chi``, per-level objectives and per-task violations.

    ``certified`` is true exactly when ``status`` is ``optimal``: every level's answer is
    exact by construction or carries a KKT certificate, to the solver's tolerances
    (:class:`humoto_cli.solvers.tolerances.Tolerances`).  ``uncertified_reason`` says why
    not otherwise.  ``widening`` is the largest relative widening of the retained rows of
    higher levels that a backend needed (0 when none; the higher levels then hold to
    within ``2 widening (1 + |b|)``).  ``warnings`` are things the caller should know even
    about a certified answer (weights beyond double precision, a widening).
    ``working_codes``: when the answer came from one active-set QP over every row, the
    backend's final working set as codes of the stacked rows (as :attr:`stacked_codes`, but
    a row is active only when it is in the working set, not whenever it lies within
    ``active_tol`` of a side; rows with equal sides have unspecified codes): what the next
    receding-horizon step's hot start starts from (``None`` otherwise).

    ``levels`` (violations and objectives), ``objectives``, ``active_set`` and ``variables``
    are computed from ``chi`` when first read (a solver's answer made by :meth:`evaluate`),
    then kept; they can also be given (and assigned) like plain attributes."""

    __slots__ = ("chi", "status", "method", "backend", "time_s", "backend_time_s", "iterations", "message",
                 "uncertified_reason", "widening", "warnings", "_levels", "_active_set", "_variables",
                 "_objectives", "_hierarchy", "_active_tol", "_values", "_codes", "_stacked", "_working")

    def __init__(self, chi: np.ndarray, status: Status, levels: list[LevelResult] | None = None,
                 active_set: ActiveSet | None = None, variables: dict[str, np.ndarray] | None = None,
                 method: str = "", backend: str = "", time_s: float = 0.0, backend_time_s: float = 0.0,
                 iterations: int = 0, message: str = "", uncertified_reason: str = "", widening: float = 0.0,
                 warnings: list[str] | None = None, working_codes=None) -> None:
        self.chi = chi
        self.status = status
        self.method = method
        self.backend = backend
        self.time_s = time_s  # wall time of the whole solve (formulation + backend calls)
        self.backend_time_s = backend_time_s  # wall time of the backend calls alone
        self.iterations = iterations
        self.message = message
        self.uncertified_reason = uncertified_reason
        self.widening = widening
        self.warnings = [] if warnings is None else warnings
        self._working = working_codes  # the codes, or a function making them
        self._levels, self._active_set, self._variables = levels, active_set, variables
        self._objectives = self._codes = self._stacked = None
        self._hierarchy, self._active_tol, self._values = None, 0.0, None

    def __repr__(self) -> str:
        return (f"Solution(status={self.status.value!r}, method={self.method!r}, backend={self.backend!r}, "
                f"n={self.chi.size}, iterations={self.iterations}, time_s={self.time_s:.3g})")

    @property
    def certified(self) -> bool:
        return self.status == Status.OPTIMAL

    # -- what is computed from chi when first asked -----------------------------------------
    def _row_values(self, k: int) -> np.ndarray:
        """``M chi`` of level ``k`` (from 0), computed once (``np.dot``: the BLAS product
        ``@`` makes, without the matmul ufunc's dispatch)."""
        r = self._values[k]
        if r is None:
            r = self._values[k] = np.dot(self._hierarchy.levels[k].stacked[0], self.chi)
        return r

    def _violation(self, k: int, level: Level) -> np.ndarray:
        """The violations (2.2) of level ``k``'s rows at ``chi``: ``r - clip(r, lower, upper)``;
        ``r - lower`` for a level known to be of equalities (what the clip gives there, to the
        bit).  Whether it is, is not asked when unknown (:attr:`Level.equalities` would compare
        every row's bounds: more than the clip costs)."""
        _, lo, hi, _ = level.stacked
        r = self._row_values(k)
        return r - lo if level.__dict__.get("equalities") else violation(r, lo, hi)

    @property
    def levels(self) -> list[LevelResult]:
        if self._levels is None and self._hierarchy is not None:
            levels = []
            for k, lv in enumerate(self._hierarchy.levels):  # one product per level, split into its tasks
                v = self._violation(k, lv)
                w = lv.stacked[3]
                tasks = {e.task.name: TaskResult(v[rows], e.weight) for e, rows in lv.task_slices}
                levels.append(LevelResult(float(w @ (v * v)), tasks))
            self._levels = levels
        return self._levels

    @levels.setter
    def levels(self, value: list[LevelResult]) -> None:
        self._levels, self._objectives = value, None

    @property
    def objectives(self) -> list[float]:
        """Per level ``w . v^2`` (2.2) at ``chi``: those the solver handed
        (:meth:`evaluate`'s ``objectives``) as given, the others computed when first read."""
        known = self._objectives
        if known is None or None in known:
            if self._levels is None and self._hierarchy is not None:  # without the per-task split
                out = []
                for k, lv in enumerate(self._hierarchy.levels):
                    if known is not None and known[k] is not None:
                        out.append(known[k])
                        continue
                    v = self._violation(k, lv)
                    out.append(float(np.dot(lv.stacked[3], v * v)))
                self._objectives = out
            else:
                self._objectives = [lv.objective for lv in self.levels]
        return self._objectives

    @property
    def active_set(self) -> ActiveSet:
        if self._active_set is None and self._hierarchy is not None:
            out: ActiveSet = {}
            for k, lv in enumerate(self._hierarchy.levels):
                level_activations(lv, self._row_values(k), self._active_tol, out)
            self._active_set = out
        return self._active_set

    @active_set.setter
    def active_set(self, value: ActiveSet) -> None:
        self._active_set = value

    @property
    def stacked_codes(self) -> np.ndarray:
        """The activation codes of every row of the hierarchy, levels in order and each
        level's rows as stacked (:attr:`Level.stacked`): one ``int8`` per row, as in
        :attr:`active_codes`.  Accepted as ``active_set_guess`` of the same hierarchy's rows."""
        if self._stacked is None:
            if self._hierarchy is not None:
                parts = [level_codes(lv, lambda k=k: self._row_values(k), self._active_tol)
                         for k, lv in enumerate(self._hierarchy.levels)]
                self._stacked = np.concatenate(parts) if parts else np.zeros(0, dtype=np.int8)
            else:
                raise ValueError("the stacked codes of a solution need its hierarchy (Solution.evaluate)")
        return self._stacked

    @property
    def working_codes(self) -> np.ndarray | None:
        """See the class docstring (given as the codes or a function making them when first read)."""
        codes = self._working
        if callable(codes):
            codes = self._working = codes()
        return codes

    @property
    def active_codes(self) -> dict[str, np.ndarray]:
        """:attr:`active_set` as integer codes, task name -> one ``int8`` per row
        (``CODE_LOWER`` -1, ``CODE_INACTIVE`` 0, ``CODE_UPPER`` 1, ``CODE_EQUALITY`` 2):
        cheaper to keep, shift and pass back as ``active_set_guess`` (which takes either)."""
        if self._codes is None:
            out: dict[str, np.ndarray] = {}
            if self._hierarchy is not None:
                codes, at = self.stacked_codes, 0
                for lv in self._hierarchy.levels:
                    for e, rows in lv.task_slices:
                        out[e.task.name] = codes[at + rows.start:at + rows.stop]
                    at += lv.stacked[1].size
            elif self._active_set is not None:
                table = {Activation.LOWER: CODE_LOWER, Activation.UPPER: CODE_UPPER, Activation.EQUALITY: CODE_EQUALITY}
                out = {name: np.array([table.get(a, CODE_INACTIVE) for a in acts], dtype=np.int8)
                       for name, acts in self._active_set.items()}
            self._codes = out
        return self._codes

    @property
    def variables(self) -> dict[str, np.ndarray]:
        if self._variables is None and self._hierarchy is not None:
            self._variables = self._hierarchy.split(self.chi)
        return self._variables

    @variables.setter
    def variables(self, value: dict[str, np.ndarray]) -> None:
        self._variables = value

    @classmethod
    def evaluate(cls, hierarchy: Hierarchy, chi: np.ndarray, status: Status, *, active_tol: float,
                 row_values: list[np.ndarray | None] | None = None, objectives: list[float | None] | None = None,
                 **info) -> Solution:
        """The solution of ``hierarchy`` at ``chi``: its violations, objectives and active set
        (within ``active_tol``, see :meth:`Hierarchy.active_set`) are computed when first
        read.  ``row_values``: ``M chi`` of the levels that the caller has already computed
        (``None`` for the others); ``objectives``: the levels' objectives the caller knows
        to the bit (``None`` for the others; e.g. ``0.0`` for a level whose rows hold exactly
        at ``chi``)."""
        return cls(chi, status, **info).evaluated(hierarchy, active_tol, row_values, objectives)

    def evaluated(self, hierarchy: Hierarchy, active_tol: float, row_values: list[np.ndarray | None] | None = None,
                  objectives: list[float | None] | None = None) -> Solution:
        """This solution (just made) as :meth:`evaluate` makes it: of ``hierarchy`` at its
        ``chi``, what is computed from ``chi`` made when first read."""
        self._hierarchy, self._active_tol, self._objectives = hierarchy, active_tol, objectives
        self._values = list(row_values) if row_values is not None else [None] * len(hierarchy.levels)
        return self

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
