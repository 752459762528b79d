"""Method ``lexicographic``: exact for any number of levels, inequalities at any level,
conflicting levels, rank-deficient and redundant rows (manual 2.3).

Levels are solved in order, each as one QP (:mod:`.level_qp`) over the set of points that
keep all higher levels optimal (:mod:`.feasible_set`).  After level ``k``:

* its equality rows and its violated inequality rows (``|v_i| > tol.pin (1 + |r_i|)``) are
  pinned at ``r* = M x*`` (recomputed from ``x*``, never taken from a solver's slack) and
  eliminated from the variables by a null-space basis;
* its satisfied inequality rows are kept as constraints, relaxed to contain ``x*``.

A level that ``x*`` already satisfies (all violations zero) costs no QP.  When the null
space is exhausted, lower levels cannot change ``chi`` and are only evaluated.  The answer
is ``optimal`` when every level QP was certified, ``uncertified`` otherwise
(:mod:`.certificate`).

Shortcuts, each exact or not taken (the general path above decides then):

* **one QP**: two levels whose level 1 is inequality rows and simple rows (hard
  constraints, as WPG v.04's walk) are solved as one QP, level 2's objective over level 1's
  rows; when level 1 holds at its answer (to ``tol.rounding``), level 1 can hold, so the
  answer is the lexicographic optimum (:func:`_one_qp`, and :func:`_fast_one_qp` for bounds
  and general inequality rows over least squares from cached pieces, general rows that
  changed but hold with a margin given to the backend as they were, checked at the answer);
* **a certified candidate**: with an active-set guess (a hot start), or for a cold start with
  DAQP the active set of DAQP's hierarchical mode, the lexicographic answer of that active
  set is computed directly and certified level by level (:mod:`.hot_start`); the solve goes
  on from the first level it does not certify.

A :class:`Workspace` (one per :class:`~humoto_cli.solvers.Solver`) keeps what repeats between
solves: Hessians with their regularisation verdicts, least-squares levels, the pattern of
level 1's bounds, the candidate's factorisations.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from functools import lru_cache
from typing import Callable

import numpy as np

from ..core.hierarchy import ActiveSet, Hierarchy, Level, Solution, Status
from ..core.task import distinct, violation
from .backends.base import Backend, Bits, fingerprint
from .certificate import finish
from .derived import ByIdentity, frozen
from .feasible_set import NO_ORIGIN, FeasibleSet, tighten_bounds, tighten_simple
from .hot_start import Candidate, hierarchical_guess
from .level_qp import HessianCache, LevelOutcome, LevelRows, guess_codes, needs_regularisation, solve_level
from .qp import EQUALITY, LOWER, QP, UPPER, SharedBlock
from .sparse_rows import GeneralRows, differing_rows, general_rows, screened_rows
from .tolerances import Tolerances, row_weights, weights_within, within_ratio


def level_rows(level: Level, offset: int) -> LevelRows:
    """The stacked rows of ``level``, whose first row is row ``offset`` of the hierarchy."""
    M, lo, hi, w = level.stacked
    return LevelRows(M, lo, hi, w, np.arange(offset, offset + M.shape[0]))


def satisfied(rows: LevelRows, x: np.ndarray, tol: float) -> bool:
    """Whether every row holds at ``x`` to ``tol (1 + |r|)`` (then the level's optimum,
    zero, is attained)."""
    r = rows.M @ x
    return bool(np.all(np.abs(violation(r, rows.lo, rows.hi)) <= tol * (1.0 + np.abs(r))))


def holds(r: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float) -> bool:
    """Whether every row of values ``r`` holds to ``tol (1 + |r|)``: ``|v_i| <= tol (1 +
    |r_i|)``, ``v`` the violation (2.2).  First by the largest excess ``max_i max(r_i - hi_i,
    lo_i - r_i) <= tol`` (at least every ``|v_i|``, computed as ``v_i``'s own subtraction:
    sufficient, the same verdict), then row by row."""
    if max((r - hi).max(initial=-np.inf), (lo - r).max(initial=-np.inf)) <= tol:
        return True
    return not np.any(np.abs(violation(r, lo, hi)) > tol * (1.0 + np.abs(r)))


def box_projection(rows: LevelRows, fs: FeasibleSet) -> np.ndarray | None:
    """The exact answer of a level of simple bounds over the whole space (nothing pinned or
    retained yet), when they intersect: the projection of ``x`` onto their box (what the
    feasibility-first level QP with ``H = I`` returns).  ``None`` otherwise."""
    m = rows.M.shape[0]
    if fs.Z is not None or fs.R.shape[0] or m == 0 or np.count_nonzero(rows.M) != m:
        return None
    if not np.all(np.count_nonzero(rows.M, axis=1) == 1):
        return None
    lb, ub = fs.lb.copy(), fs.ub.copy()
    none = np.full(fs.n, NO_ORIGIN)
    tighten_bounds(rows.M, rows.lo, rows.hi, rows.origins, lb, ub, none, none.copy())
    if np.any(lb > ub):
        return None
    return np.clip(fs.x, lb, ub)


def adopt(fs: FeasibleSet, rows: LevelRows, x: np.ndarray, tol: Tolerances, last: bool = False) -> None:
    """Make the solved level part of the feasible set (see the module docstring); after the
    last level only the point is kept (nothing below needs the null space)."""
    fs.move_to(x)
    if last:
        return
    r = rows.M @ x
    v = violation(r, rows.lo, rows.hi)
    pinned = (rows.lo == rows.hi) | (np.abs(v) > tol.pin * (1.0 + np.abs(r)))
    fs.pin(rows.M[pinned], tol.rank)
    keep = ~pinned
    fs.retain(rows.M[keep], np.minimum(rows.lo, r)[keep], np.maximum(rows.hi, r)[keep],
              rows.origins[keep])


class Workspace:
    """What a :class:`~humoto_cli.solvers.Solver` keeps between solves besides the backend's
    own workspaces: each level's Hessian (:class:`HessianCache`), the recent distinct
    least-squares levels of one-QP hierarchies (:class:`_Squares`), the pattern of their
    level 1's simple rows, and the recent factorisations of hot-start candidates
    (:class:`.hot_start.Structure`).  Every reuse is decided by comparing numbers (callers
    may write new numbers into the arrays they passed before), except for arrays that are
    read-only down to their memory, which cannot change: what is derived from those is kept
    with them, by their identity (:mod:`.derived`)."""

    def __init__(self, shortcuts: bool = True) -> None:
        #: False: every level by the general path (no one-QP, no certified candidate; for
        #: comparisons)
        self.shortcuts = shortcuts
        self.hessians: dict[int, HessianCache] = {}
        self.bounds: _BoundsPattern | None = None
        self.squares: OrderedDict[tuple, _Squares] = OrderedDict()
        self.last_squares: _Squares | None = None
        self.structures: dict = {}  # the hot start's recent factorisations and last matrices (.hot_start)
        self.rows: np.ndarray | None = None  # the general rows _fast_one_qp last gave the backend
        #: the backend iterations and time of the one QPs of the current solve (:func:`_fast_one_qp`)
        self.spent: tuple[int, float] = (0, 0.0)
        self.kept = None  # DAQP with a kept factor (backends/kept_factor_backend.py), made when first needed

    def kept_factor(self, backend: Backend) -> Backend:
        """DAQP on the least-distance form with the Hessian's factor kept and updated across
        solves (:mod:`.backends.kept_factor_backend`), for large one-QP hierarchies with general rows
        (:data:`KEPT_FACTOR_N`)."""
        if self.kept is None:
            from .backends.kept_factor_backend import KeptFactorBackend

            self.kept = KeptFactorBackend(backend.tolerances)
        return self.kept

    def squares_of(self, M: np.ndarray, w: np.ndarray, tol: Tolerances) -> _Squares:
        """The least-squares data of rows ``M``, weights ``w``: for read-only arrays (a
        compiled structure's) kept with them (:data:`_SQUARES`), else kept for the
        :data:`SQUARES_KEPT` most recent distinct ones (a receding horizon cycles through
        few)."""
        extra = (tol.singular, tol.weight_ratio)
        entry = _SQUARES.get((M, w), extra)
        if entry is not None:
            self.last_squares = entry
            return entry
        last = self.last_squares  # (consecutive steps share their level 2, or most of it)
        if last is not None and last.M.matches(M) and last.w.matches(w):
            return last
        key = (M.shape, fingerprint(M), fingerprint(w))
        entry = self.squares.get(key)
        if entry is not None and entry.M.matches(M) and entry.w.matches(w):
            self.squares.move_to_end(key)
        else:
            near = last is not None and last.M.shape == M.shape and last.w.matches(w)
            entry = _Squares(M, w, tol, last if near else None, last)
            self.squares[key] = entry
            if len(self.squares) > SQUARES_KEPT:
                self.squares.popitem(last=False)
        if frozen(M) and frozen(w):
            _SQUARES.put((M, w), entry, extra)
        self.last_squares = entry
        return entry

    def bounds_pattern(self, M: np.ndarray) -> _BoundsPattern:
        """The simple rows of ``M``: for a read-only ``M`` kept with it (:data:`_PATTERNS`),
        else from the last call when ``M`` has its pattern (see :meth:`_BoundsPattern.matches`)."""
        pattern = _PATTERNS.get((M,))
        if pattern is not None:
            return pattern
        if self.bounds is None or not self.bounds.matches(M):
            self.bounds = _BoundsPattern(M)
            if frozen(M):
                self.bounds.kept = general_rows(M) if self.bounds.general.size else None
                _PATTERNS.put((M,), self.bounds)
        return self.bounds

    def level1(self, M: np.ndarray) -> tuple[_BoundsPattern, GeneralRows | None]:
        """:meth:`bounds_pattern` and what is kept with ``M``'s general rows
        (:func:`.sparse_rows.general_rows`; ``None`` without general rows): one look-up for
        a read-only ``M`` whose pattern is kept with it."""
        pattern = _PATTERNS.get((M,))
        if pattern is not None:
            return pattern, pattern.kept
        pattern = self.bounds_pattern(M)
        return pattern, general_rows(M) if pattern.general.size else None

    def hessian(self, slot: int) -> HessianCache:
        cache = self.hessians.get(slot)
        if cache is None:
            cache = self.hessians[slot] = HessianCache()
        return cache


class _BoundsPattern:
    """Which rows of a level are simple (one non-zero) and where, for a matrix ``M``: the
    bounds they make are then written from ``lo``/``hi`` without looking at ``M`` again."""

    def __init__(self, M: np.ndarray) -> None:
        nz = M != 0
        self.nz = Bits(nz)
        count = np.count_nonzero(nz, axis=1)
        self.simple = count == 1
        self.rows = np.flatnonzero(self.simple)
        self.cols = np.argmax(nz[self.rows], axis=1)
        self.gains = M[self.rows, self.cols]
        self.positive = self.gains > 0
        self.unique = distinct(self.cols)
        self.general = np.array(np.flatnonzero(~self.simple & (count > 0)))  # (memory of its own, not a view of nonzero's)
        self.general.setflags(write=False)  # (the rows kept with a read-only M are recognised by it, :mod:`.sparse_rows`)

        n = M.shape[1]
        #: every column bounded once with gain 1: the bounds are a permutation of the rows'
        self.perm = self.inverse = None
        if self.unique and self.rows.size == M.shape[0] == n and np.all(self.gains == 1.0):
            self.perm = np.empty(n, dtype=int)
            self.perm[self.cols] = self.rows
            self.inverse = self.cols  # row i bounds column inverse[i]
        #: one row per column, not a permutation: a column's bounds as one gather from
        #: ``[lo, hi, -inf, inf]`` divided by its gain (1 on the unbounded columns)
        self.lower_at = self.upper_at = self.divisors = None
        if self.unique and self.perm is None:
            m, r = M.shape[0], self.rows
            self.lower_at, self.upper_at = np.full(n, 2 * m), np.full(n, 2 * m + 1)
            self.lower_at[self.cols] = np.where(self.positive, r, m + r)
            self.upper_at[self.cols] = np.where(self.positive, m + r, r)
            self.divisors = np.ones(n)
            self.divisors[self.cols] = self.gains
        self.gains2 = self.gains ** 2  # |row|^2 of a row of one non-zero
        self.gain_max = float(np.max(np.abs(self.gains), initial=0.0))
        self._w: Bits | None = None  # the weights of the last weights_ok, its ratio and its verdict
        self._w_ratio, self._w_ok = 0.0, False
        self._w_frozen: np.ndarray | None = None  # those weights when read-only (recognised by identity)
        #: what is kept with the general rows of the read-only M a pattern is kept with
        #: (:meth:`Workspace.level1`; :mod:`.sparse_rows`)
        self.kept: GeneralRows | None = None

    def matches(self, M: np.ndarray) -> bool:
        """Whether ``M`` has this pattern: the same non-zeros, the same numbers in its simple
        rows (its general rows' numbers are read from ``M`` itself)."""
        return self.nz.matches(M != 0) and bool((M[self.rows, self.cols] == self.gains).all())

    def bounds(self, lo: np.ndarray, hi: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``lb <= x <= ub`` from the simple rows ``lo_i <= g_i x_c <= hi_i``: on a column
        the intersection of its rows' intervals (the largest ``lo_i / g_i`` and the smallest
        ``hi_i / g_i``, sides swapped for ``g_i < 0``; one row per column when ``unique``),
        ``-inf``/``+inf`` on the other columns."""
        if self.perm is not None:
            return lo[self.perm], hi[self.perm]
        if self.lower_at is not None:
            sides = np.concatenate((lo, hi, _INFINITE_SIDES))
            return sides[self.lower_at] / self.divisors, sides[self.upper_at] / self.divisors
        r, c, g = self.rows, self.cols, self.gains
        lb, ub = np.full(n, -np.inf), np.full(n, np.inf)
        blo = np.where(self.positive, lo[r], hi[r]) / g
        bhi = np.where(self.positive, hi[r], lo[r]) / g
        if self.unique:
            lb[c], ub[c] = blo, bhi
        else:
            np.maximum.at(lb, c, blo)
            np.minimum.at(ub, c, bhi)
        return lb, ub

    def bound_codes(self, codes: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
        """Activation codes of the bounds from the guessed codes of the rows they come from
        (as :func:`.level_qp.active_guess` maps them)."""
        out = np.zeros(lb.size, dtype=np.int8)
        if self.perm is not None:
            rc = codes[self.perm]
            out[(rc == LOWER) & (lb > -np.inf)] = LOWER
            out[(rc == UPPER) & (ub < np.inf)] = UPPER
            return out
        rc, c = codes[self.rows], self.cols
        if self.unique:
            out[c] = np.where((rc == LOWER) & (lb[c] > -np.inf), LOWER, np.where((rc == UPPER) & (ub[c] < np.inf), UPPER, 0))
            return out
        # several rows on a column: its bound is guessed active when one of its rows is
        lower, upper = np.zeros(lb.size, dtype=bool), np.zeros(lb.size, dtype=bool)
        lower[c[rc == LOWER]] = True
        upper[c[rc == UPPER]] = True
        out[lower & (lb > -np.inf)] = LOWER
        out[upper & ~lower & (ub < np.inf)] = UPPER
        return out

    def weights_ok(self, w: np.ndarray, ratio: float) -> bool:
        """Whether the effective weights ``w_i g_i^2`` of the simple rows span at most
        ``ratio`` (kept for the last ``w``)."""
        if w is self._w_frozen and self._w_ratio == ratio and frozen(w):  # (a structure's weights: one object)
            return self._w_ok
        if self._w is None or not self._w.matches(w):
            eff = w[self.rows] * self.gains2
            self._w, self._w_ok = Bits(w), bool(not eff.size or eff.max() <= ratio * eff.min())
            self._w_ratio = ratio
        elif self._w_ratio != ratio:
            self._w = None
            return self.weights_ok(w, ratio)
        self._w_frozen = w if frozen(w) else None
        return self._w_ok

    def feasible_set(self, rows: LevelRows, x: np.ndarray) -> FeasibleSet:
        """The level's rows as a feasible set at ``x``: simple rows as bounds, the others as
        retained rows (not relaxed: ``x`` need not satisfy them)."""
        n = x.size
        lb, ub = np.full(n, -np.inf), np.full(n, np.inf)
        lbo, ubo = np.full(n, NO_ORIGIN), np.full(n, NO_ORIGIN)
        lo, hi, origins = rows.lo, rows.hi, rows.origins
        tighten_simple(self.rows, self.cols, self.gains, self.unique, lo, hi, origins, lb, ub, lbo, ubo)
        gen = self.general
        if gen.size:
            keep = _bounded(gen, lo, hi)
            return FeasibleSet(x, None, rows.M[keep], lo[keep].copy(), hi[keep].copy(), origins[keep], lb, ub, lbo, ubo)
        return FeasibleSet(x, None, np.zeros((0, n)), _EMPTY, _EMPTY, _NO_ORIGINS, lb, ub, lbo, ubo)


#: distinct least-squares levels kept by a :class:`Workspace`
SQUARES_KEPT = 32
#: least-squares levels and level-1 bound patterns of read-only rows (compiled structures:
#: the structures of a program are at most 256, :mod:`humoto_cli.spec.structure`)
_SQUARES, _PATTERNS = ByIdentity(256), ByIdentity(256)


class _Squares:
    """A level of equality rows ``M x = b`` (weights ``w``) as the objective of a QP in
    ``z = x - x0``: ``H = 2 M'WM`` and ``2 w`` (the gradient ``g = M' (2 w * (M x0 - b))``
    is the caller's); whether ``H`` is singular to rounding
    (:func:`.level_qp.needs_regularisation`) and whether the rows' effective weights stay
    within :attr:`Tolerances.weight_ratio` (then the level needs no weight warning,
    whatever the answer).

    ``near``: the data of rows of the same shape and weights (the last step's level 2: a
    receding horizon changes few columns, e.g. the footsteps' in the DCM parametrisation).
    ``H_ij = 2 sum_k w_k M_ki M_kj`` depends on columns ``i`` and ``j`` only, so only the
    rows and columns of ``H`` of the changed columns are computed anew, the others kept (the
    same numbers up to the last bit of the sums' order); ``shares`` then says that ``H``'s
    leading block up to the first changed column is ``near``'s (:class:`.qp.SharedBlock`:
    the kept factor's backend updates its factor from there without comparing them), else
    it is ``None``.

    The gradient (:meth:`gradient`) of a large level (at least :data:`LEAD_MIN_SIZE` entries)
    whose leading columns are those of an earlier level's (``near``'s up to its first changed
    column, or ``lead_from``'s, the last level of any shape, when they are equal) is computed
    from that level's leading block (:attr:`lead`, one read-only array shared by the levels
    that have it, read at every step: in the core's caches) and a copy of its own trailing
    columns (:attr:`tail`): WPG v.04 in the DCM parametrisation at N = 64, whose 26
    structures share their first 128 of 138-144 columns (the CoP's and the DCM's), the
    footsteps' their own."""

    __slots__ = ("M", "w", "twice_w", "H", "singular", "weights_ok", "shares", "lead", "tail")

    def __init__(self, M: np.ndarray, w: np.ndarray, tol: Tolerances, near: _Squares | None = None,
                 lead_from: _Squares | None = None) -> None:
        self.M, self.w = Bits(M), Bits(w)
        self.twice_w = 2.0 * w  # (the gradient's 2 W, as 2.0 * w * r evaluates it: the same bits)
        changed = None if near is None else np.flatnonzero((near.M.array() != M).any(axis=0))
        self.lead = _leading_block(M, near if near is not None else lead_from, changed)
        self.tail = None
        if self.lead is not None:
            self.tail = M[:, self.lead.shape[1]:].copy()
            self.tail.setflags(write=False)
        self.shares = None
        if changed is not None and changed.size <= M.shape[1] // NEAR_SHARE:
            self.H = near.H.copy()
            cols = M.T @ ((2.0 * w)[:, None] * M[:, changed])
            self.H[:, changed] = cols
            self.H[changed, :] = cols.T
            self.shares = SharedBlock(near.H, int(changed[0]) if changed.size else M.shape[1])
        else:
            self.H = (2.0 * (M.T * w)) @ M
        self.singular = needs_regularisation(self.H, M.shape[1], tol.singular)
        self.weights_ok = within_ratio(row_weights(M, w), tol.weight_ratio)

    def gradient(self, M: np.ndarray, x0: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``g = M' (2 w * (M x0 - b))`` (``M`` the level's rows, whose numbers these are):
        with a leading block ``L = M[:, :c]``, ``M x0 = L x0[:c] + T x0[c:]`` and ``g = (L' v,
        T' v)`` (``T`` the trailing columns): the dense products' sums grouped otherwise
        (the same numbers to rounding)."""
        L = self.lead
        if L is None:
            return M.T @ (self.twice_w * (M @ x0 - b))
        c, T = L.shape[1], self.tail
        v = self.twice_w * (L @ x0[:c] + T @ x0[c:] - b)
        g = np.empty(x0.size)
        g[:c] = L.T @ v
        g[c:] = T.T @ v
        return g


def _leading_block(M: np.ndarray, other: _Squares | None, changed: np.ndarray | None) -> np.ndarray | None:
    """The leading block of ``M``'s columns its gradient reads from ``other``'s (:class:`_Squares`):
    ``other``'s own (or its leading columns) when ``M``'s first columns are those (known
    from ``changed``, the columns where ``M`` differs from ``other``'s rows of its shape, else
    compared), else for ``other`` of ``M``'s shape a read-only copy of ``M``'s columns before
    the first changed one; ``None`` when ``M`` is small (:data:`LEAD_MIN_SIZE`), or the block
    would be less than half of its columns."""
    m, n = M.shape
    if M.size < LEAD_MIN_SIZE or other is None:
        return None
    first = n if changed is None or not changed.size else int(changed[0])
    L = other.lead
    if L is not None and L.shape[0] == m:
        c = min(L.shape[1], first)
        if 2 * c >= n and (changed is not None or np.array_equal(M[:, :c], L[:, :c])):
            return L if c == L.shape[1] else L[:, :c]
    if changed is None or 2 * first < n:
        return None
    L = M[:, :first].copy()
    L.setflags(write=False)
    return L


#: a least-squares level of at least this many entries may have its gradient computed from a
#: leading block shared with other levels (:class:`_Squares`); N = 16's and Pepper's are smaller
LEAD_MIN_SIZE = 8192


#: a level 2 whose changed columns are at most 1/NEAR_SHARE of its columns has its Hessian
#: updated from the last one's (:class:`_Squares`), else computed whole
NEAR_SHARE = 4

#: one-QP hierarchies with general rows and at least this many variables go to DAQP with a
#: kept factor (:meth:`Workspace.kept_factor`): WPG v.04 in the DCM parametrisation (N >= 27,
#: whose Hessian changes in its footsteps' columns at every step); below, DAQP's own
#: factorisation costs less than keeping one
KEPT_FACTOR_N = 64

_EMPTY = np.zeros(0)
_INFINITE_SIDES = np.array([-np.inf, np.inf])
_NO_ORIGINS = np.zeros(0, dtype=int)
_EMPTY_CODES = np.zeros(0, dtype=np.int8)
#: a turned general row at least this share of its interval inside both its bounds at the
#: start is screened by :func:`_fast_one_qp` (one active at the last answer, turned a little,
#: is not: it would fail at the answer and cost a second QP)
SCREEN_MARGIN = 0.01
#: the backend workspace slot of a one-QP hierarchy's QP (the levels' slots are 0, 1, ...)
ONE_QP_SLOT = -1


def _bounded(rows: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The ``rows`` with a finite side (the others can never be violated): ``rows`` itself
    when all have one."""
    bounded = np.isfinite(lo[rows]) | np.isfinite(hi[rows])
    return rows if bounded.all() else rows[bounded]


def _inequalities(rows: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """``(keep, lo[keep], hi[keep])`` for the ``rows`` with a finite side (:func:`_bounded`),
    or ``(None, None, None)`` when one of the ``rows`` is not an inequality ``lo < hi``."""
    lk, hk = lo[rows], hi[rows]
    width = hk - lk  # (> 0 exactly where lo < hi, NaN where a side is; finite where both sides are)
    least = width.min(initial=np.inf)
    if not least > 0.0:
        return None, None, None
    if width.max(initial=0.0) < np.inf:  # every row an inequality with both sides finite
        return rows, lk, hk
    bounded = (lk > -np.inf) | (hk < np.inf)  # (lo < hi: a side is finite when it is not its infinity)
    if bounded.all():
        return rows, lk, hk
    return rows[bounded], lk[bounded], hk[bounded]


def one_qp_shape(hierarchy: Hierarchy, ws: Workspace) -> bool:
    """Whether ``hierarchy`` is one QP when its level 1 can hold: two levels, level 1 of
    inequality rows and simple rows (bounds, ``lo == hi`` allowed): hard constraints then."""
    if len(hierarchy.levels) != 2:
        return False
    M, lo, hi, _ = hierarchy.levels[0].stacked
    inequality = lo < hi
    if inequality.all():
        return True
    return bool(np.all(inequality | ws.bounds_pattern(M).simple))


def _fast_one_qp(hierarchy: Hierarchy, backend: Backend, tol: Tolerances, ws: Workspace, start: np.ndarray,
                 guessed: Callable[[], np.ndarray | None], max_iterations, time_limit, guess_given: bool,
                 screen: bool = True, offered: bool = False):
    """:func:`_one_qp` for its commonest cases, without the general machinery: level 1 bounds
    (several on a variable make the intersection of their intervals: Pepper's base velocity
    bounds and its first base accelerations') and (optionally) general inequality rows
    ``lo < hi`` (the DCM parametrisation's CoP-in-support rows), level 2 least squares
    (equality rows), an exact backend (an active-set method) and a regular Hessian: the QP
    in ``y = x - x0`` (``x0`` the start projected onto the bounds) is ``min 1/2 y'Hy + g'y``
    subject to
    ``lb - x0 <= y <= ub - x0`` and ``lo - C x0 <= C y <= hi - C x0`` (``C`` the general
    rows with a finite side), written from cached pieces (the pattern of the bounds, ``H``
    and its verdicts per distinct level 2).  Its answer is taken when it is a vertex that
    holds the bounds and rows to ``tol.rounding`` (as :func:`.level_qp.solve_level` takes
    it) and level 1's rows hold at it (as :func:`_one_qp` requires): then level 1 is at its
    optimum and, ``H`` being regular, the answer is the unique lexicographic optimum.
    ``None`` whenever anything else is met (the caller then takes the general route);
    otherwise ``(x, outcome, row_values, weights_ok, working, objectives)``, ``x`` the point after level
    1 when the caller's iteration or time limit stopped the QP (``outcome`` says so; bounds
    only), ``weights_ok`` when no level can need a weight warning, ``working`` a function
    giving the backend's final working set as stacked codes of the hierarchy's rows when
    level 1's rows are the bounds themselves (:attr:`Solution.working_codes`), else ``None``,
    ``objectives`` the levels' objectives known without a pass over their rows (level 1's
    ``0.0`` when its rows are the bounds, of gain 1, and ``x`` lies inside them: every
    violation is then 0 to the bit; :meth:`Solution.evaluate`), else ``None``.

    ``guessed()`` gives the active-set guess (stacked codes or ``None``).  A guess only
    ``offered`` (a function the caller passed: the receding-horizon loop's shifted active
    set) is not asked for from a backend that keeps its working sets
    (:attr:`.Backend.keeps_working_sets`, DAQP): the QP starts from the working set kept for
    the same Hessian (an earlier step of the same structure), or from none for a new one.
    Measured (``benchmarks/bench_steps.py``, section 8, and the long horizons), DAQP takes as
    long from there as from the shifted guess on the walks and Pepper, less at N = 64, and
    making the guess costs ~15 µs a step (~100 µs at N = 64).  A guess given (codes or an
    active set) is taken unless the backend keeps the working set of an earlier solve on the
    same Hessian (:meth:`.Backend.has_working_set`).

    ``screen``: a general row that differs from the one the backend was last given at its
    place (Pepper's body offset turns with the heading) but holds at ``x0`` with a margin of
    :data:`SCREEN_MARGIN` of its interval on both sides (and is not guessed active) is given
    as that old row without bounds, so that the backend's ``A`` (and what it made of it) is
    kept; the QP without the row has the answer of the QP with it when the row holds there
    (the check of level 1's rows below), else the QP is solved again with its true rows
    (within what is left of ``time_limit``).

    A large sparse read-only level 1 (:mod:`.sparse_rows`; WPG v.04 in the DCM
    parametrisation at N = 64) takes its row values ``M1 x`` from its non-zeros (the same
    numbers to rounding), and its rows ``C`` given to the backend are read-only objects kept
    with ``M1``: the same ``M1`` and ``keep`` give the same ``qp.C``, and the same ``C``
    screened after the same last rows the same screened one (never written: screening
    copies).  A large level 2 whose leading columns are an earlier one's takes its gradient
    from their shared block (:meth:`_Squares.gradient`, the same numbers to rounding)."""
    if not backend.exact:
        return None
    M1, lo1, hi1, w1 = hierarchy.levels[0].stacked
    pattern, general = ws.level1(M1)  # (general: kept with a large sparse M1, :mod:`.sparse_rows`)
    gen = pattern.general
    if pattern.rows.size + gen.size != lo1.size:
        return None
    keep = gen
    if gen.size:  # (their sides read once: the general rows must be inequalities; those with a finite side are kept)
        keep, lk, hk = _inequalities(gen, lo1, hi1)
        if keep is None:
            return None
    level2 = hierarchy.levels[1]
    if not level2.equalities:
        return None
    M2, lo2, _, w2 = level2.stacked
    n = start.size
    lb, ub = pattern.bounds(lo1, hi1, n)
    if pattern.perm is None and (lb > ub).any():  # (a permutation of rows, lo <= hi, keeps lb <= ub)
        return None
    squares = ws.squares_of(M2, w2, tol)
    if squares.singular and (backend.needs_pd or gen.size):
        return None  # (general rows: only a unique optimum makes the answer independent of the start)
    x0 = np.minimum(np.maximum(start, lb), ub)  # from the projection of the start onto the box, as the general path
    g = squares.gradient(M2, x0, lo2)
    m1 = lo1.size
    solver = ws.kept_factor(backend) if gen.size and n >= KEPT_FACTOR_N and backend.name == "daqp" else backend
    if offered and solver.keeps_working_sets:
        codes = None
    else:
        codes = None if solver.has_working_set(ONE_QP_SLOT, squares.H, keep.size) else guessed()
    screened = False
    if gen.size:
        if general is None:
            C = M1[keep]
            c0 = C @ x0
        else:  # (one read-only object while M1 and keep repeat)
            C = general.rows(M1, keep)
            c0 = general.sparse.times(x0)[keep]
        l, u, row_codes = lk - c0, hk - c0, None if codes is None else codes[:m1][keep]
        old = ws.rows if screen else None
        if old is not None and old.shape == C.shape and old is not C:
            margin = SCREEN_MARGIN * (u - l)  # (rows with an infinite side are not screened)
            stale = (l < -margin) & (u > margin)
            if row_codes is not None:
                stale &= row_codes == 0
            stale &= differing_rows(C, old)
            if screened := bool(stale.any()):  # (l and u are this call's own arrays; a read-only C is copied)
                C = screened_rows(C, old, stale)
                np.copyto(l, -np.inf, where=stale)
                np.copyto(u, np.inf, where=stale)
        ws.rows = C
    else:
        C = _no_rows(n)
        l = u = _EMPTY
        row_codes = _EMPTY_CODES
    qp = QP(squares.H, g, C, l, u, lb - x0, ub - x0, kept_H=True, shares=squares.shares)
    active = None if codes is None else (row_codes, pattern.bound_codes(codes[:m1], lb, ub))
    res = solver.solve(qp, slot=ONE_QP_SLOT, y0=np.zeros(n) if guess_given else None, active=active,
                       max_iter=max_iterations, time_limit=time_limit)
    ws.spent = (ws.spent[0] + res.iterations, ws.spent[1] + res.time_s)  # (counted when the answer is not taken)
    status, y = res.status, res.y
    if status is not Status.OPTIMAL or y is None:
        if status in (Status.MAX_ITERATIONS, Status.TIME_LIMIT) and (max_iterations is not None or time_limit is not None) \
                and not gen.size:  # (with general rows the point after level 1 is not known without their QP)
            # the caller's limit, in level 2: the answer is the point after level 1
            return x0, LevelOutcome(None, status, res.iterations, res.time_s, False, res.message), None, False, None, None
        return None
    out = LevelOutcome(None, status, res.iterations, res.time_s, True, res.message)
    x = x0 + y
    if res.infeasibility is not None:  # (measured on this y by the backend's own check)
        outside = res.infeasibility
    else:
        outside = qp.infeasibility(y) if gen.size else float(np.maximum(lb - x, x - ub).max())
    if outside > tol.rounding and outside > tol.rounding * (1.0 + float(np.abs(y).max())):  # (1 + |y| >= 1)
        return None  # a vertex outside the bounds or rows by more than rounding: the general route polishes it
    r1 = None
    if gen.size or outside * pattern.gain_max > tol.rounding:  # (else every row g x holds to rounding (1 + |r|))
        r1 = M1 @ x if general is None else general.sparse.times(x)
        if not holds(r1, lo1, hi1, tol.rounding):
            if not screened:
                return None
            left = None if time_limit is None else time_limit - out.backend_time_s
            if left is not None and left <= 0.0:
                return None
            again = _fast_one_qp(hierarchy, backend, tol, ws, start, guessed, max_iterations, left, guess_given, False,
                                 offered)
            if again is not None:  # the work of both QPs
                again[1].iterations += out.iterations
                again[1].backend_time_s += out.backend_time_s
            return again
    out.x = x
    if gen.size:  # level 1's weights over all its rows (the general rows' numbers are not in the pattern)
        weights1 = weights_within([(M1, w1)], tol.weight_ratio) if general is None else \
            general.weights_within(M1, w1, tol.weight_ratio)
    else:
        weights1 = pattern.weights_ok(w1, tol.weight_ratio)
    working = None
    if pattern.perm is not None and res.multipliers is not None:  # level 1's rows are the bounds, permuted
        lam, inverse, m2 = res.multipliers, pattern.inverse, lo2.size

        def working() -> np.ndarray:  # (made when asked for: the next step's guess may not need it)
            return np.concatenate((np.sign(lam[:n][inverse]).astype(np.int8), _equality_codes(m2)))
    # level 1's rows the bounds themselves (gain 1) and x inside them: its violation is 0 to the bit
    known = [0.0, None] if r1 is None and pattern.perm is not None and outside <= 0.0 else None
    return x, out, [r1, None], squares.weights_ok and bool(weights1), working, known


@lru_cache(maxsize=64)
def _no_rows(n: int) -> np.ndarray:
    """The ``0 x n`` rows of a QP without general rows (one object per size: the backend
    recognises it)."""
    return np.zeros((0, n))


@lru_cache(maxsize=64)
def _equality_codes(m: int) -> np.ndarray:
    """``m`` codes ``EQUALITY`` (read-only, kept per size)."""
    codes = np.full(m, EQUALITY, dtype=np.int8)
    codes.setflags(write=False)
    return codes


def _one_qp(hierarchy: Hierarchy, backend: Backend, tol: Tolerances, ws: Workspace, start: np.ndarray,
            codes, max_iterations, time_limit, guess_given: bool):
    """The two levels as one QP (:func:`one_qp_shape`): level 2's objective subject to level
    1's rows.  Exact when level 1 can hold, which the answer shows: its rows hold at it (to
    ``tol.rounding``), so level 1 is at its optimum (zero) and the answer optimises level 2
    over the points that keep it there, i.e. it is the lexicographic optimum.  Returns
    ``(x, outcome, rows)`` with ``x`` None when that is not shown (level 1 cannot hold, the
    backend failed, no certificate): the general path decides then."""
    l1 = level_rows(hierarchy.levels[0], 0)
    l2 = level_rows(hierarchy.levels[1], l1.M.shape[0])
    fs = ws.bounds_pattern(l1.M).feasible_set(l1, start)
    if np.any(fs.lb > fs.ub):
        return None, None, (l1, l2)
    if fs.R.shape[0] == 0:  # bounds only: from the projection of the start onto the box, as the general path
        fs.x = np.minimum(np.maximum(start, fs.lb), fs.ub)
    out = solve_level(l2, fs, backend, tol, slot=ONE_QP_SLOT, z0=np.zeros(fs.n) if guess_given else None,
                      guess=codes, max_iter=max_iterations, time_limit=time_limit, retry_on=(),
                      cache=ws.hessian(ONE_QP_SLOT))
    if out.status in (Status.MAX_ITERATIONS, Status.TIME_LIMIT) and (max_iterations is not None or time_limit is not None) \
            and (fs.R.shape[0] == 0 or satisfied(l1, fs.x, tol.rounding)):
        return fs.x, out, (l1, l2)  # the caller's limit, in level 2: the answer is the point after level 1
    if out.status != Status.OPTIMAL or not out.certified or not satisfied(l1, out.x, tol.rounding):
        return None, out, (l1, l2)
    return out.x, out, (l1, l2)


def solve_lexicographic(
    hierarchy: Hierarchy,
    backend: Backend,
    *,
    guess: np.ndarray | None = None,
    active_set_guess: ActiveSet | np.ndarray | None = None,
    max_iterations: int | None = None,
    time_limit: float | None = None,
    tol: Tolerances,
    workspace: Workspace | None = None,
) -> Solution:
    """Solve ``hierarchy`` lexicographically.  ``guess`` is the starting point (among equal
    optima the answer stays close to it); on early termination the answer is the point after
    the last completed level (optimal for all levels above) with status ``max_iterations`` /
    ``time_limit``.

    Two shortcuts come first, each verified, the general path deciding when they cannot show
    their answer exact: a two-level hierarchy whose level 1 is hard constraints is solved as
    one QP (:func:`_one_qp`), and with an active-set guess the lexicographic answer of that
    active set is computed directly and certified level by level (:mod:`.hot_start`); the
    solve continues from the first level it does not certify.  ``workspace``: what a
    :class:`~humoto_cli.solvers.Solver` keeps between solves."""
    t0 = time.perf_counter()
    ws = Workspace() if workspace is None else workspace
    start = np.zeros(hierarchy.n) if guess is None else np.array(guess, dtype=float)
    lazy = callable(active_set_guess)  # (a function giving the guess: asked for when it is used)
    codes = None if lazy else guess_codes(hierarchy, active_set_guess)

    def asked() -> np.ndarray | None:
        nonlocal codes, lazy
        if lazy:
            codes, lazy = guess_codes(hierarchy, active_set_guess()), False
        return codes

    levels = hierarchy.levels
    common = {"time_limit": time_limit, "method": "lexicographic", "backend": backend.name}

    def remaining() -> float | None:
        return None if time_limit is None else time_limit - (time.perf_counter() - t0)

    iterations, backend_time = 0, 0.0
    fs, first, all_rows = None, 0, None  # first: the first level the general path solves
    prefix = None  # M x of the levels a candidate certified, when the solve goes on from it
    if ws.shortcuts and (time_limit is None or remaining() > 0):
        limit = remaining() if time_limit is not None and backend.supports_time_limit else None
        ws.spent = (0, 0.0)
        fast = _fast_one_qp(hierarchy, backend, tol, ws, start, asked, max_iterations, limit, guess is not None,
                            offered=lazy) if len(levels) == 2 else None
        if fast is None:  # the work of a one QP whose answer was not taken counts too
            iterations, backend_time = ws.spent
        else:
            x, out, values, weights_ok, working, known = fast
            status, message = Status.OPTIMAL, ""
            if out.status != Status.OPTIMAL:
                status, message = out.status, f"level 2: {out.message or out.status.value}"
            return finish(hierarchy, x, status, tol, outcomes={2: out} if out.status == Status.OPTIMAL else {},
                          message=message, time_s=time.perf_counter() - t0, backend_time_s=out.backend_time_s,
                          iterations=out.iterations, row_values=values, weights_checked=weights_ok,
                          working_codes=working, objectives=known, **common)
        codes = asked()
        if len(levels) == 2 and one_qp_shape(hierarchy, ws):
            x, out, pair = _one_qp(hierarchy, backend, tol, ws, start, codes, max_iterations, limit, guess is not None)
            if out is not None:
                iterations += out.iterations
                backend_time += out.backend_time_s
            if x is not None:
                status, message, outcomes = Status.OPTIMAL, "", {}
                if out is not None and out.status != Status.OPTIMAL:
                    status, message = out.status, f"level 2: {out.message or out.status.value}"
                elif out is not None:
                    outcomes[2] = out
                return finish(hierarchy, x, status, tol, outcomes=outcomes, message=message,
                              time_s=time.perf_counter() - t0, backend_time_s=backend_time, iterations=iterations,
                              **common)
            all_rows = list(pair)  # level 1 cannot hold (or the QP failed): the general path decides
        else:
            all_rows = _all_rows(hierarchy)
            guessed = codes
            if guessed is None and backend.name == "daqp" and len(levels) > 1:
                # a cold start: DAQP's hierarchical mode guesses the active set
                guessed, spent, steps = hierarchical_guess(all_rows, hierarchy.n, time_limit=remaining())
                backend_time += spent
                iterations += steps
            if guessed is not None:
                candidate = Candidate(all_rows, start, guessed, tol, ws.structures)
                first, values = candidate.certify()
                if first == len(levels):
                    return finish(hierarchy, candidate.x, Status.OPTIMAL, tol, outcomes={},
                                  time_s=time.perf_counter() - t0, backend_time_s=backend_time, iterations=iterations,
                                  row_values=values, weights_checked=candidate.structure.weights_ok(tol.weight_ratio),
                                  **common)
                scale = 1.0 + float(np.max(np.abs(start), initial=0.0))
                if first > 0 and float(np.max(np.abs(candidate.x - start), initial=0.0)) <= CONTINUE_SPAN * scale:
                    # the certified levels make the feasible set; the solve goes on from there
                    fs = FeasibleSet(candidate.x)
                    for k in range(first):
                        adopt(fs, all_rows[k], candidate.x, tol)
                    prefix = [values[k] for k in range(first)]
                else:
                    first = 0
    codes = asked()
    if fs is None:
        fs = FeasibleSet(start)
    if all_rows is None:
        all_rows = _all_rows(hierarchy)
    status, message = Status.OPTIMAL, ""
    outcomes: dict[int, LevelOutcome] = {}
    last = len(levels) - 1
    for k in range(first, len(levels)):
        rows = all_rows[k]
        x = fs.x
        if fs.dof > 0 and not satisfied(rows, fs.x, tol.rounding):
            left = remaining()
            if left is not None and left <= 0:
                status, message = Status.TIME_LIMIT, f"time limit reached before level {k + 1}"
                break
            x = box_projection(rows, fs)
            if x is not None:
                adopt(fs, rows, x, tol, last=k == last)
                continue
            out = solve_level(rows, fs, backend, tol, slot=k, z0=None if guess is None else np.zeros(fs.dof),
                              guess=codes, max_iter=max_iterations,
                              time_limit=left if backend.supports_time_limit else None,
                              cache=ws.hessian(k))
            iterations += out.iterations
            backend_time += out.backend_time_s
            if out.status != Status.OPTIMAL:
                # every level QP is feasible (z = 0), so "infeasible" is a backend failure
                status = Status.FAILED if out.status == Status.INFEASIBLE else out.status
                message = f"level {k + 1}: {out.message or out.status.value}"
                break
            x = out.x
            outcomes[k + 1] = out
        adopt(fs, rows, x, tol, last=k == last)
    if prefix is not None and not _kept(all_rows, prefix, fs.x, tol):
        # the levels certified at the candidate lost their optimum on the way (rounding from
        # a far candidate): solve again from the start, every level by the general path
        again = solve_lexicographic(hierarchy, backend, guess=guess, max_iterations=max_iterations,
                                    time_limit=remaining(), tol=tol, workspace=Workspace(shortcuts=False))
        again.time_s = time.perf_counter() - t0
        again.iterations += iterations
        again.backend_time_s += backend_time
        return again
    return finish(hierarchy, fs.x, status, tol, outcomes=outcomes, message=message, time_s=time.perf_counter() - t0,
                  backend_time_s=backend_time, iterations=iterations, **common)


#: A candidate that certified some levels only is where the solve goes on from when it lies
#: within this many times ``1 + max |start|`` of the start (farther, rounding would cost the
#: levels below: the solve starts again from the start).
CONTINUE_SPAN = 1e3


def _kept(all_rows: list[LevelRows], prefix: list[np.ndarray], x: np.ndarray, tol: Tolerances) -> bool:
    """Whether the levels certified at the candidate (row values ``prefix``) are still
    optimal at ``x``: their violations are those of the candidate, to ``tol.pin``."""
    for rows, r0 in zip(all_rows, prefix):
        r = rows.M @ x
        v, v0 = violation(r, rows.lo, rows.hi), violation(r0, rows.lo, rows.hi)
        if np.any(np.abs(v - v0) > tol.pin * (1.0 + np.abs(r0))):
            return False
    return True


def _all_rows(hierarchy: Hierarchy) -> list[LevelRows]:
    out, offset = [], 0
    for level in hierarchy.levels:
        rows = level_rows(level, offset)
        offset += rows.M.shape[0]
        out.append(rows)
    return out
