"""Least-squares tasks ``lower <= A chi <= upper`` (manual Part I, 2.1 and 2.5.2.2).

A task is a set of rows of the decision vector ``chi`` (length ``n``).  Its *violation*
``v`` is defined by (2.2): ``lower <= A chi - v <= upper`` with the least ``|v|``, i.e.
``v = r - clip(r, lower, upper)`` for ``r = A chi``: zero when a row is satisfied,
negative below its lower bound, positive above its upper bound.

Sparsity types (the table of 2.5.2.2) are detected from the matrix, never declared:

=============  ==========================================================
``DENSE``      ``A chi``: a general dense matrix
``SEGMENT``    ``A S chi``: dense on a contiguous segment of ``chi``
``WEIGHTED``   ``G I chi``: one non-zero per row (a gain), distinct columns
``SELECTION``  ``I chi``: one unit entry per row, distinct columns
=============  ==========================================================

``WEIGHTED`` and ``SELECTION`` tasks are *simple*: when they are hard constraints they
become simple bounds of the solver (a ``G I`` row ``lo <= g x_i <= hi`` is the bound
``lo/g <= x_i <= hi/g``, swapped for ``g < 0``).

Bound types (the columns of that table): ``=0``, ``=b``, ``lb<=``, ``<=ub``, ``lb<=..<=ub``.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np


class Sparsity(str, enum.Enum):
    DENSE = "A"
    SEGMENT = "AS"
    WEIGHTED = "GI"
    SELECTION = "I"


class BoundType(str, enum.Enum):
    ZERO = "=0"
    EQUAL = "=b"
    LOWER = "lb<="
    UPPER = "<=ub"
    BOTH = "lb<=..<=ub"


def distinct(values: np.ndarray) -> bool:
    """Whether the numbers of ``values`` are all different (sorted and compared: ``np.unique``
    would import ``numpy.ma`` at its first call, 10-40 ms of a fresh process's first step)."""
    s = np.sort(values, axis=None)
    return bool((s[1:] != s[:-1]).all())


def violation(r: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The violation (2.2) of rows with values ``r``: ``r - clip(r, lower, upper)``."""
    return r - np.minimum(np.maximum(r, lower), upper)  # np.clip's wrapper costs more than the work


def _rows(value, m: int) -> np.ndarray:
    """A bound as a fresh float vector of ``m`` rows (a scalar broadcasts)."""
    v = np.array(value, dtype=float)
    if v.ndim == 0:
        return np.full(m, float(v))
    return v if v.shape == (m,) else np.array(np.broadcast_to(v, (m,)))


@dataclass(frozen=True, eq=False)
class Task:
    """Rows ``lower <= A chi <= upper`` over a decision vector of length ``n``.

    ``A`` is stored dense (``m x n``); the sparsity and bound types are derived from it.
    Equality rows have ``lower == upper``.  Infinite bounds are ``+-inf``.
    """

    name: str
    A: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self) -> None:
        A = np.asarray(self.A, dtype=float)
        if A.ndim != 2:
            A = np.atleast_2d(A)
        m = A.shape[0]
        lower, upper = _rows(self.lower, m), _rows(self.upper, m)
        if not np.isfinite(A).all():
            raise ValueError(f"task {self.name!r}: A has non-finite entries")
        # NaN fails lower <= upper; one pass each for the common case
        bad = not (lower <= upper).all() or np.inf in lower or -np.inf in upper
        if bad:
            if np.any(np.isnan(lower)) or np.any(np.isnan(upper)):
                raise ValueError(f"task {self.name!r}: bounds contain NaN")
            if np.any(lower > upper):
                i = int(np.argmax(lower > upper))
                raise ValueError(f"task {self.name!r}: row {i}: lower {lower[i]} > upper {upper[i]}")
            if np.any(lower == np.inf) or np.any(upper == -np.inf):
                raise ValueError(f"task {self.name!r}: a lower bound of +inf or an upper bound of -inf")
        if A is self.A:
            A = A.copy()
        for arr in (A, lower, upper):
            arr.setflags(write=False)
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)

    # -- constructors -----------------------------------------------------------------
    @classmethod
    def bounds(cls, name: str, n: int, indices, lower=-np.inf, upper=np.inf, gains=None) -> Task:
        """Simple bounds ``lower <= g_i chi[i] <= upper`` on ``indices`` (types I / G I)."""
        idx = np.asarray(indices, dtype=int)
        A = np.zeros((idx.size, n))
        A[np.arange(idx.size), idx] = 1.0 if gains is None else np.asarray(gains, dtype=float)
        return cls(name, A, lower, upper)

    @classmethod
    def equality(cls, name: str, A, b=0.0) -> Task:
        """``A chi = b`` (types ``=0`` / ``=b``)."""
        return cls(name, A, b, b)

    # -- structure --------------------------------------------------------------------
    @property
    def n_rows(self) -> int:
        return self.A.shape[0]

    @property
    def n_vars(self) -> int:
        return self.A.shape[1]

    @cached_property
    def is_equality(self) -> np.ndarray:
        """Mask of equality rows (``lower == upper``)."""
        return self.lower == self.upper

    @cached_property
    def sparsity(self) -> Sparsity:
        nz = self.A != 0
        per_row = nz.sum(axis=1)
        if self.n_rows and np.all(per_row == 1):
            cols = np.argmax(nz, axis=1)
            if distinct(cols):
                gains = self.A[np.arange(self.n_rows), cols]
                return Sparsity.SELECTION if np.all(gains == 1.0) else Sparsity.WEIGHTED
        used = np.flatnonzero(nz.any(axis=0))
        if used.size and used.size < self.n_vars:
            return Sparsity.SEGMENT
        return Sparsity.DENSE

    @cached_property
    def segment(self) -> tuple[int, int]:
        """``(offset, length)`` of the smallest contiguous column range holding all non-zeros."""
        used = np.flatnonzero((self.A != 0).any(axis=0))
        if used.size == 0:
            return (0, 0)
        return (int(used[0]), int(used[-1] - used[0] + 1))

    @cached_property
    def bound_type(self) -> BoundType:
        if np.all(self.is_equality):
            return BoundType.ZERO if np.all(self.lower == 0) else BoundType.EQUAL
        has_lower = np.isfinite(self.lower)
        has_upper = np.isfinite(self.upper)
        if not has_upper.any():
            return BoundType.LOWER
        if not has_lower.any():
            return BoundType.UPPER
        return BoundType.BOTH

    @property
    def is_simple(self) -> bool:
        """A ``G I`` or ``I`` task: it maps to simple bounds of the solver."""
        return self.sparsity in (Sparsity.WEIGHTED, Sparsity.SELECTION)

    @classmethod
    def trusted(cls, name: str, A: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> Task:
        """A task on rows that are known to be valid (read-only ``A`` of ``m x n``, ``lower``
        and ``upper`` of ``m`` rows, checked where they were made): no validation, no copy."""
        t = object.__new__(cls)
        d = t.__dict__  # (written key by key: cheaper than a keyword dict and an update)
        d["name"], d["A"], d["lower"], d["upper"] = name, A, lower, upper
        return t

    # -- evaluation -------------------------------------------------------------------
    def violation(self, chi: np.ndarray) -> np.ndarray:
        """Violation (2.2) of every row at ``chi``."""
        return violation(self.A @ chi, self.lower, self.upper)


@dataclass(frozen=True)
class WeightedTask:
    """A task inside a level: it adds ``weight * ||v||^2`` to the level's objective."""

    task: Task
    weight: float = 1.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.weight) and self.weight > 0):
            raise ValueError(f"task {self.task.name!r}: weight must be finite and > 0, got {self.weight}")

    @classmethod
    def trusted(cls, task: Task, weight: float) -> WeightedTask:
        """A weighted task whose weight is known to be finite and > 0."""
        e = object.__new__(cls)
        d = e.__dict__
        d["task"], d["weight"] = task, weight
        return e


@dataclass(frozen=True)
class Level:
    """A priority level: the objective ``sum_t w_t ||v_t||^2`` (manual 2.2, 2.5)."""

    entries: tuple[WeightedTask, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "entries",
            tuple(e if isinstance(e, WeightedTask) else WeightedTask(e) for e in self.entries),
        )
        if not self.entries:
            raise ValueError("a level needs at least one task")

    @cached_property
    def stacked(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """All rows of the level: ``(M, lower, upper, row_weight)``."""
        M = np.vstack([e.task.A for e in self.entries])
        lo = np.concatenate([e.task.lower for e in self.entries])
        hi = np.concatenate([e.task.upper for e in self.entries])
        w = np.concatenate([np.full(e.task.n_rows, e.weight) for e in self.entries])
        return M, lo, hi, w

    @cached_property
    def task_slices(self) -> list[tuple[WeightedTask, slice]]:
        """Each entry with the slice of its rows in :attr:`stacked`."""
        out, start = [], 0
        for e in self.entries:
            out.append((e, slice(start, start + e.task.n_rows)))
            start += e.task.n_rows
        return out

    @cached_property
    def equalities(self) -> bool:
        """Whether every row is an equality (``lower == upper``; a level made by
        :meth:`stacked_rows` is told, its maker knows it from the tasks' kinds)."""
        _, lo, hi, _ = self.stacked
        return bool(np.array_equal(lo, hi))

    @cached_property
    def spans(self) -> tuple[tuple[str, float, slice], ...]:
        """Each task's name, weight and the slice of its rows in :attr:`stacked` (what
        :attr:`task_slices` says without the tasks: a level made by :meth:`stacked_rows` shares
        it between the steps of one structure and makes no task objects for it)."""
        return tuple((e.task.name, e.weight, s) for e, s in self.task_slices)

    @classmethod
    def stacked_rows(cls, M: np.ndarray, lower: np.ndarray, upper: np.ndarray, weights: np.ndarray,
                     spans: tuple[tuple[str, float, slice], ...], equalities: bool | None = None) -> Level:
        """A level from rows already stacked and known to be valid (read-only arrays: ``M`` of
        ``m x n``, ``lower``, ``upper`` and the per-row ``weights`` of ``m`` rows) and the
        ``spans`` of its tasks (see :attr:`spans`); ``equalities``: ``True`` when every row
        is known to be an equality, ``lower`` and ``upper`` the same numbers (``None``:
        compared when asked).  Nothing is copied or checked; the tasks of :attr:`entries`
        are views of the rows, made when first asked for."""
        level = object.__new__(_StackedLevel)
        level.__dict__.update(stacked=(M, lower, upper, weights), spans=spans)
        if equalities:
            level.__dict__["equalities"] = True
        return level

    def objective(self, chi: np.ndarray) -> float:
        """``sum_t w_t ||v_t(chi)||^2``."""
        return float(sum(e.weight * np.sum(e.task.violation(chi) ** 2) for e in self.entries))


class _StackedLevel(Level):
    """A :class:`Level` made by :meth:`Level.stacked_rows`: its entries are views of the
    stacked rows, made when first asked for."""

    @cached_property
    def entries(self) -> tuple[WeightedTask, ...]:
        M, lo, hi, _ = self.stacked
        return tuple(WeightedTask.trusted(Task.trusted(name, M[s], lo[s], hi[s]), w) for name, w, s in self.spans)

    @cached_property
    def task_slices(self) -> list[tuple[WeightedTask, slice]]:
        """Each entry with the slice of its rows: its span's."""
        return [(e, span[2]) for e, span in zip(self.entries, self.spans)]
