"""Hot starts that skip the QPs: the lexicographic answer of a guessed active set, verified.

With an active set guessed for every level (the previous answer's, :attr:`Solution.active_set`),
the equality-constrained lexicographic problem has a closed form (as in LexLS): level by level,
the rows held as equalities (equality rows, and inequality rows guessed at a bound, with that
bound as target) are solved in weighted least squares over the null space of those of the
levels above — one factorisation per level (Cholesky of the normal equations or QR when the
reduced rows have full rank, SVD otherwise; dense LAPACK) — and the rest of each level is left
free.  The factorisations depend on the matrices and the active set only (:class:`Structure`):
a solver keeps the recent ones, and a hot start whose rows and active set repeat only
re-solves the right-hand sides.  When the level matrices are not those of the last solve
(a receding horizon that moves its columns at every step) and the guess has the shape
(leading simple working rows, fewer working rows above the last level than free columns, a
last level of full column rank), the same point is one KKT solve instead, whose matrix is kept with read-only rows
(:mod:`.kkt_start`): less than a new factorisation per level; the level-by-level
construction takes over where its certificate is not final.

That *candidate* is then verified against the real problem, level by level, with the same
definitions as the QP path (:mod:`.lexicographic`, :mod:`.feasible_set`): at the candidate
``x``, level ``k`` must be optimal over the set that keeps the levels above optimal, i.e. the
KKT conditions of ``min sum w v(x)^2`` (the true violations, every row of the level) subject
to the pinned rows of the levels above (equality rows and rows violated by more than
``tol.pin``: free multipliers) and their retained rows (a sign at the bound they touch, zero
strictly inside).  The multipliers are the least-squares ones, found by back substitution
through the levels' factorisations (the candidate's own working rows; any other constraint
gets zero; when dependent working rows leave the multipliers a choice, the smallest change
that gives every retained row its sign is found by a small QP).  Stationarity is checked to
``tol.rounding`` scaled by the magnitude of the level's gradient terms (``|H| |y| + |g|`` of
its QP) and ``sqrt(n)``, the signs to ``tol.rounding (1 + max |multiplier|)``: the polish's
tests (:mod:`.polish`).  A level that passes is exactly optimal (convexity); the answer is
certified when all do.
Otherwise the levels that passed are kept and the normal solve continues from the first that
did not (:func:`.lexicographic.solve_lexicographic`).
"""

from __future__ import annotations

import math
import time
from functools import lru_cache

import numpy as np

from ..core.task import distinct, violation
from .backends.base import Bits, fingerprint
from .kkt_start import FULL_RANK, Direct, classify, refined_solve, signs_hold, stationarity_tolerance, targets
from .level_qp import LevelRows
from .qp import LOWER, UPPER
from .tolerances import Tolerances, row_weights, within_ratio


#: recent structures kept for reuse (:class:`Candidate`'s ``cache``)
STRUCTURES_KEPT = 16

#: where a :class:`Candidate`'s ``cache`` keeps the fingerprints of the last solve's matrices
LAST_MATRICES = "last matrices"


class _Factor:
    """What level ``j`` of the candidate left for the multipliers of the levels below: its
    working rows and the factorisation of their reduced matrix ``D M_E Z``."""

    __slots__ = ("E", "side", "ME", "Z", "simple", "P", "D", "cols", "gains", "_left_null", "DB", "G", "DBt", "_G_inverse")

    def __init__(self, E, side, ME, Z) -> None:
        self.E, self.side, self.ME, self.Z = E, side, ME, Z  # E: row indices; side: LOWER/UPPER/0 (equality)
        self.simple = False
        self.P = self.D = self.cols = self.gains = None  # P: pinv((D M_E Z)'), for the multipliers
        self._left_null = None  # multipliers of the working rows that change nothing (dependent rows)
        self.DB = None  # D M_E Z when its left null space is computed on demand
        self.G = self.DBt = None  # the last level's normal equations (DB'DB, DB'): its step without P
        self._G_inverse = None  # G^-1, made at the first step

    def step(self, resid: np.ndarray) -> np.ndarray:
        """The least-norm weighted least-squares step ``z`` of ``D M_E Z z = D resid``:
        ``P' D resid``, or from the normal equations when ``P`` was not formed (the last
        level, whose multipliers no level needs), by their kept inverse refined once
        (:func:`.kkt_start.refined_solve`: a kept structure's steps re-solve, they do not
        factorise again)."""
        if self.P is None:
            if self._G_inverse is None:
                self._G_inverse = np.linalg.inv(self.G)  # (G passed the Cholesky test: positive definite)
            return refined_solve(self._G_inverse, self.G, self.DBt @ (self.D * resid))
        return self.P.T @ (self.D * resid)

    @property
    def left_null(self) -> np.ndarray | None:
        """``D`` times a basis of the left null space of ``D M_E Z`` (``None``: empty)."""
        if self._left_null is None and self.DB is not None:
            Q = np.linalg.qr(self.DB, mode="complete")[0]
            self._left_null = self.D[:, None] * Q[:, self.DB.shape[1]:]
            self.DB = None
        return self._left_null

    def has_left_null(self) -> bool:
        return self._left_null is not None or self.DB is not None


def _reduce(M: np.ndarray, Z) -> np.ndarray:
    """``M Z`` for ``Z`` the identity (None), a column selection (int array) or a matrix."""
    if Z is None:
        return M
    if Z.ndim == 1:
        return M[:, Z]
    return M @ Z


def _project(g: np.ndarray, Z) -> np.ndarray:
    """``Z' g``."""
    if Z is None:
        return g
    if Z.ndim == 1:
        return g[Z]
    return Z.T @ g


class Structure:
    """The factorisation of the working rows of every level for given level matrices,
    weights and working sets (which rows are held, at which bound): it depends on no
    right-hand side, so a hot start whose matrices and active set repeat (a receding
    horizon with time-invariant rows, an answer that did not change) reuses it and only
    re-solves the triangular and orthogonal products."""

    def __init__(self, levels: list[LevelRows], works: list, tol: Tolerances) -> None:
        self.tol = tol
        self.M = [Bits(rows.M) for rows in levels]  # the numbers this structure is for
        self.w = [Bits(rows.w) for rows in levels]
        self.works = works
        n = levels[0].M.shape[1] if levels else 0
        Z = None  # identity
        dof = n
        factors: list[_Factor | None] = []
        for j, (rows, work) in enumerate(zip(levels, works)):
            if dof == 0 or work is None:
                factors.append(None)
                continue
            E, side = work
            ME = rows.M[E]
            f = _Factor(E, side, ME, Z)
            B = _reduce(ME, Z)
            step = self._simple(f, B, Z, n) if (Z is None or Z.ndim == 1) else None
            if step is None:  # general rows: weighted least squares (Cholesky, QR or SVD)
                step = self._general(f, B, rows.w[E], Z, n, last=j == len(levels) - 1)
            Z, dof = step
            factors.append(f)
        self.factors = factors
        offsets, blocks = [], []
        at = 0
        for f in factors:
            offsets.append(at)
            if f is not None:
                blocks.append(f.ME)
                at += f.E.size
        self.offsets, self.m_work = offsets + [at], at
        self.ME = np.vstack(blocks) if blocks else np.zeros((0, n))
        # the stacked working rows as indices of the rows of all levels, and their sides
        starts = np.cumsum([0] + [rows.M.shape[0] for rows in levels])
        used = [(starts[j] + f.E, f.side) for j, f in enumerate(factors) if f is not None]
        self.work_index = np.concatenate([e for e, _ in used]) if used else np.zeros(0, dtype=int)
        self.work_side = np.concatenate([side for _, side in used]) if used else np.zeros(0, dtype=np.int8)
        self.null: dict[int, np.ndarray] = {}  # see Candidate._null_block
        self.sign_models: dict[tuple, _SmallestFeasible] = {}
        self._weights_ok: bool | None = None
        self._abs: list[np.ndarray | None] = [None] * len(levels)  # see abs_M

    def abs_M(self, k: int) -> np.ndarray:
        """``|M|`` of level ``k`` (computed once)."""
        a = self._abs[k]
        if a is None:
            a = self._abs[k] = np.abs(self.M[k].array())
        return a

    def weights_ok(self, ratio: float) -> bool:
        """Whether every level's effective row weights ``w |M_i|^2`` (all rows) span at most
        ``ratio``: then no level needs a weight warning, whatever the answer."""
        if self._weights_ok is None:
            ok = True
            for M, w in zip(self.M, self.w):
                M, w = M.array(), w.array()
                ok = ok and within_ratio(row_weights(M, w), ratio)
            self._weights_ok = ok
        return self._weights_ok

    def matches(self, levels: list[LevelRows], works: list) -> bool:
        if len(levels) != len(self.M):
            return False
        for rows, M, w, work, mine in zip(levels, self.M, self.w, works, self.works):
            if (work is None) != (mine is None) or M.shape != rows.M.shape:
                return False
            if work is not None and not all(a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()
                                            for a, b in zip(work, mine)):
                return False
            if not (M.matches(rows.M) and w.matches(rows.w)):
                return False
        return True

    def _simple(self, f: _Factor, B: np.ndarray, Z, n: int):
        """Working rows of one non-zero each on distinct free columns (bounds at a bound):
        they fix those columns.  ``None`` when the rows are not of that kind."""
        nz = B != 0
        if not (np.count_nonzero(nz, axis=1) == 1).all():
            return None
        pos = np.argmax(nz, axis=1)
        if not distinct(pos):
            return None
        f.simple, f.cols, f.gains = True, (pos if Z is None else Z[pos]), B[np.arange(pos.size), pos]
        free = np.ones(n if Z is None else Z.size, dtype=bool)
        free[pos] = False
        Znew = np.flatnonzero(free) if Z is None else Z[free]
        return Znew, Znew.size

    def _general(self, f: _Factor, B: np.ndarray, w: np.ndarray, Z, n: int, last: bool = False):
        """Weighted least squares over the free directions, the least-norm step: by the
        normal equations (Cholesky) or QR when the reduced rows have full column or row rank
        (well conditioned), by SVD with the rank threshold of :meth:`FeasibleSet.pin`
        otherwise.  Keeps ``P = pinv((D B)')`` for the multipliers,
        the new null space and the left null space (dependent rows); the ``last`` level's
        multipliers are never needed: with full column rank it keeps the normal equations
        for its step (:meth:`_Factor.step`) instead of ``P``."""
        D = np.sqrt(w)
        DB = B * D[:, None]
        m, d = DB.shape
        scale = max(1.0, math.sqrt(float(row_weights(f.ME, w).max(initial=0.0))))  # the largest |D_i M_i|
        P = N = left = None
        if m >= d:  # as many rows as free directions or more: full column rank?
            # the normal equations, when their Cholesky pivots show full rank (the last
            # level's steps then solve them by their kept inverse refined once,
            # :meth:`_Factor.step`: a residual at rounding while cond(G) eps is small, and
            # what the certificate tests is that residual)
            G = DB.T @ DB
            try:
                L = np.linalg.cholesky(G)
            except np.linalg.LinAlgError:
                L = None
            if L is not None:
                diag = np.diagonal(L)
                if diag.size and diag.min() > FULL_RANK * max(scale, float(diag.max())):
                    if last:  # no null space left, no multipliers needed: the normal equations
                        f.G, f.DBt, f.D = G, DB.T, D
                        return np.zeros((n, 0)), 0
                    Linv = np.linalg.inv(L)
                    P = DB @ (Linv.T @ Linv)  # D B (B'D'D B)^-1 = pinv((D B)')
                    N = np.zeros((d, 0))
                    if m > d:
                        f.DB = DB  # its left null space, when the multipliers need it (see left_null)
        else:  # fewer rows: full row rank?
            Q, R = np.linalg.qr(DB.T, mode="complete")
            diag = np.abs(np.diagonal(R))
            if diag.size and diag.min() > FULL_RANK * max(scale, float(diag.max())):
                P = np.linalg.solve(R[:m], Q[:, :m].T)  # R^-1 Q1'
                N = Q[:, m:]
        if P is None:
            U, sv, Vt = np.linalg.svd(DB, full_matrices=True)
            rank = int(np.sum(sv > self.tol.rank * scale))
            P = U[:, :rank] @ (Vt[:rank] / sv[:rank, None])
            N = Vt[rank:].T
            left = U[:, rank:] if rank < m else None
        f.P, f.D = P, D
        if left is not None and left.shape[1]:
            f._left_null = D[:, None] * left
        if Z is None:
            Znew = N
        elif Z.ndim == 1:
            Znew = np.zeros((n, N.shape[1]))
            Znew[Z] = N
        else:
            Znew = Z @ N
        return Znew, Znew.shape[1]


@lru_cache(maxsize=64)
def every_row(m: int) -> tuple[np.ndarray, np.ndarray]:
    """``(E, side)`` of a level whose ``m`` rows are all equalities (shared read-only
    arrays, one pair per size: a few sizes in a run)."""
    E, side = np.arange(m), np.zeros(m, dtype=np.int8)
    E.flags.writeable = side.flags.writeable = False
    return E, side


def working_rows(rows: LevelRows, codes: np.ndarray):
    """``(E, side)``: the rows of a level held as equalities for an active-set guess
    (equality rows, side 0, and inequality rows guessed at a finite bound, side
    :data:`LOWER`/:data:`UPPER`), or ``None``."""
    lo, hi = rows.lo, rows.hi
    eq = lo == hi
    n_eq = np.count_nonzero(eq)  # (cheaper than eq.all() and eq.any())
    if n_eq == eq.size:
        return every_row(lo.size)
    if not codes.size:
        return (np.flatnonzero(eq), np.zeros(n_eq, dtype=np.int8)) if n_eq else None
    c = codes[rows.origins]
    guessed = np.abs(c) == 1  # LOWER or UPPER
    some_eq = n_eq > 0
    E = np.flatnonzero(guessed | eq) if some_eq else np.flatnonzero(guessed)
    if not E.size:
        return None
    side = c[E]
    if some_eq:
        eqE = eq[E]
        side = np.where(eqE, 0, side).astype(np.int8)
    keep = np.isfinite(np.where(side == LOWER, lo[E], hi[E]))  # (an equality row's bound: itself)
    if some_eq:
        keep |= eqE
    if not keep.all():
        E, side = E[keep], side[keep]
        if not E.size:
            return None
    return E, side.astype(np.int8, copy=False)


class Candidate:
    """The candidate answer of an active-set guess (see the module docstring): by one KKT
    solve when the guess allows it (:class:`.kkt_start.Direct`) and the level matrices are
    not those of the last solve, else, or when that is not certified, level by level.
    ``cache``: what a solver keeps between candidates, a dict of recent :class:`Structure`
    objects to reuse (and extend), least recent first, and under :data:`LAST_MATRICES` the
    fingerprints of the last solve's level matrices (matrices that repeat make the kept
    factorisations pay: then the candidate is built level by level)."""

    def __init__(self, levels: list[LevelRows], x0: np.ndarray, codes: np.ndarray, tol: Tolerances,
                 cache: dict | None = None) -> None:
        self.levels, self.tol = levels, tol
        self._x0, self._cache = x0, cache
        self._works = [working_rows(rows, codes) for rows in levels]
        self._prints = None
        self.direct = None
        if cache is None or not self._matrices_repeat(cache):
            self.direct = Direct.build(levels, x0, self._works, tol)
        if self.direct is not None:
            self.x, self.structure = self.direct.x, self.direct
        else:
            self._by_levels()

    def _matrices_repeat(self, cache: dict) -> bool:
        """Whether every level's matrix and weights are those of the last solve (by their
        fingerprints, from the last level up: in a receding horizon the last level changes
        first), recording this solve's (``None`` for those not computed: they count as
        changed next time, and then all are computed)."""
        levels = self.levels
        last = cache.pop(LAST_MATRICES, None)
        known = last is not None and len(last) == len(levels) and None not in last
        prints: list = [None] * len(levels)
        repeat = known
        for j in range(len(levels) - 1, -1, -1):
            rows = levels[j]
            prints[j] = (rows.M.shape, fingerprint(rows.M), fingerprint(rows.w))
            if repeat and prints[j] != last[j]:
                repeat = False
                if known:
                    break
        cache[LAST_MATRICES] = prints
        if repeat:
            self._prints = prints
        return repeat

    def _by_levels(self) -> None:
        """The candidate level by level, from a kept :class:`Structure` when one matches."""
        levels, works, tol, cache = self.levels, self._works, self.tol, self._cache
        structure = key = None
        if cache is not None:
            prints = self._prints or [(rows.M.shape, fingerprint(rows.M), fingerprint(rows.w)) for rows in levels]
            key = tuple(p + (None if work is None else (work[0].tobytes(), work[1].tobytes()),)
                        for p, work in zip(prints, works))
            structure = cache.get(key)
            if structure is not None and not structure.matches(levels, works):
                structure = None  # a fingerprint collision
        if structure is None:
            structure = Structure(levels, works, tol)
        if cache is not None:
            cache.pop(key, None)
            cache[key] = structure
            while len(cache) > STRUCTURES_KEPT + (LAST_MATRICES in cache):
                del cache[next(k for k in cache if k != LAST_MATRICES)]
        self.structure = structure
        self.factors = structure.factors
        self.offsets, self.m_work, self.ME = structure.offsets, structure.m_work, structure.ME
        x = np.array(self._x0, dtype=float)
        held = []  # the targets of the stacked working rows
        for rows, f in zip(levels, self.factors):
            if f is None:
                continue
            b = targets(rows, f.E, f.side)
            held.append(b)
            resid = b - f.ME @ x
            if f.simple:
                x[f.cols] += resid / f.gains
            elif f.P is None or f.P.shape[0]:
                z = f.step(resid)
                Z = f.Z
                if Z is None:
                    x += z
                elif Z.ndim == 1:
                    x[Z] += z
                else:
                    x += Z @ z
        self.x = x
        self.b_work = np.concatenate(held) if held else np.zeros(0)

    # -- the certificate ------------------------------------------------------------------
    def _back_substitute(self, G: np.ndarray, below: int, nu: np.ndarray) -> None:
        """The least-squares multipliers (into ``nu``, indexed like the stacked working rows)
        of the working rows of levels ``< below`` for the gradient(s) ``G`` (a vector, or one
        per column): level by level upwards, each level's from the part of ``G`` in its free
        directions.  ``G`` is updated in place to the residual ``G + sum M_E' nu``."""
        for j in range(below - 1, -1, -1):
            f = self.factors[j]
            if f is None:
                continue
            if f.simple:
                part = -(G[f.cols].T / f.gains).T
            elif f.P.shape[0]:
                part = -(f.D * (f.P @ _project(G, f.Z)).T).T
            else:
                continue
            G += f.ME.T @ part
            nu[self.offsets[j]:self.offsets[j] + f.E.size] = part

    def _classify(self, values, viols) -> None:
        """The masks of :func:`.kkt_start.classify` over the stacked working rows."""
        idx = self.structure.work_index
        r, v = np.concatenate(values)[idx], np.concatenate(viols)[idx]
        self.free, self.at_lo, self.at_hi, self.inside, self.wrong_sign = \
            classify(r, v, self.b_work, self.structure.work_side, self.tol)

    def certify(self) -> tuple[int, list[np.ndarray]]:
        """``(k, values)``: the number of leading levels that are certified optimal at the
        candidate, and each level's row values ``M x``."""
        if self.direct is not None:
            k, values, final = self.direct.certify()
            if k == len(self.levels) or final:
                return k, values
            self.direct = None  # not certified, the levels might be: level by level
            self._by_levels()
        x = self.x
        values = [rows.M @ x for rows in self.levels]
        viols = [violation(r, rows.lo, rows.hi) for r, rows in zip(values, self.levels)]
        self._classify(values, viols)
        abs_x = np.abs(x)
        for k, rows in enumerate(self.levels):
            v = viols[k]
            if not v.any():
                continue  # every row holds: the level's optimum (zero) is attained
            grad = rows.M.T @ (2.0 * rows.w * v)
            # the grad + M_E' nu = 0 test (the polish's): rounding scaled by the gradient's
            # terms (|H| |y| + |g| of the level QP) and sqrt(n), not by the multipliers
            stat_tol = stationarity_tolerance(rows.M, rows.w, v, values[k], abs_x, self.tol, self.structure.abs_M(k))
            p = self.offsets[k]
            nu = np.zeros(p)
            g = grad.copy()
            self._back_substitute(g, k, nu)
            if float(np.abs(g).max(initial=0.0)) > stat_tol:
                return k, values
            if not self._signs_hold(nu, p) and not any(
                    other is not None and float(np.abs(grad + self.ME[:p].T @ other).max(initial=0.0)) <= stat_tol
                    and self._signs_hold(other, p) for other in self._signed_multipliers(nu, k)):
                return k, values
        return len(self.levels), values

    def _signs_hold(self, nu: np.ndarray, p: int) -> bool:
        """:func:`.kkt_start.signs_hold` for the multipliers ``nu`` of the first ``p``
        working rows."""
        return signs_hold(nu, self.wrong_sign[:p], self.inside[:p], self.tol)

    def _null_block(self, j: int) -> np.ndarray:
        """Multipliers that change nothing, one per column (over the stacked working rows),
        from level ``j``'s dependent working rows (its left null space), with the
        multipliers of the levels above that cancel what they leave (computed once)."""
        block = self.structure.null.get(j)
        if block is None:
            f = self.factors[j]
            L = f.left_null
            block = np.zeros((self.m_work, L.shape[1]))
            block[self.offsets[j]:self.offsets[j] + f.E.size] = L
            self._back_substitute(f.ME.T @ L, j, block)
            self.structure.null[j] = block
        return block

    def _signed_multipliers(self, nu: np.ndarray, k: int):
        """Other multipliers with the same stationarity residual, when the working rows are
        dependent (the least-squares ones are then one choice among many): ``nu`` plus a
        combination of the null multipliers of the levels above ``k`` that gives every
        retained row its sign (:class:`_SmallestFeasible`), in turn: the combination found
        for this level last time when it still does, then the smallest (``None`` when there
        is none).  Nothing when the rows above are independent."""
        blocks = [self._null_block(j) for j in range(k) if self.factors[j] is not None and self.factors[j].has_left_null()]
        if not blocks:
            return
        p = self.offsets[k]
        Np = np.hstack(blocks)[:p] if len(blocks) > 1 else blocks[0][:p]
        fixed = ~self.free[:p]
        if not fixed.any():
            return
        margin = 0.25 * self.tol.rounding * (1.0 + float(np.abs(nu).max()))
        lo = np.where(self.at_lo[:p], -np.inf, -margin)[fixed] - nu[fixed]
        hi = np.where(self.at_hi[:p], np.inf, margin)[fixed] - nu[fixed]
        key = (p, len(blocks), fixed.tobytes())
        models = self.structure.sign_models  # levels with the same rows above share the QP's matrices
        model = models.get(key)
        if model is None:
            model = models[key] = _SmallestFeasible(Np[fixed])
        for t in model.solve(lo, hi, margin, k):
            yield None if t is None else nu + Np @ t


class _SmallestFeasible:
    """A ``t`` with ``lo <= A t <= hi`` (to ``tol``, DAQP's primal tolerance), for one ``A``
    and bounds that change, asked for by several levels (``level``): the last one found for
    that level when it still holds the bounds (any such ``t`` serves the certificate, which
    checks the multipliers it makes: a hot start that repeats, or moves little, finds them
    again without a QP), else the smallest (DAQP; ``H = I``; the factorisation is kept)."""

    def __init__(self, A: np.ndarray) -> None:
        self.A = np.ascontiguousarray(A)
        self.model = None
        self.tol = None
        self.last: dict[int, np.ndarray] = {}  # level -> its last t (a level of the hierarchy each)

    def solve(self, lo: np.ndarray, hi: np.ndarray, tol: float, level: int):
        """The candidates in turn (a generator; ``None``: DAQP found none)."""
        t = self.last.get(level)
        if t is not None:
            r = self.A @ t
            if (r >= lo - tol).all() and (r <= hi + tol).all():
                yield t
        t = self._smallest(lo, hi, tol)
        if t is None:
            self.last.pop(level, None)
        else:
            self.last[level] = t
        yield t

    def _smallest(self, lo: np.ndarray, hi: np.ndarray, tol: float) -> np.ndarray | None:
        from ctypes import c_int

        import daqp

        bu, bl = np.minimum(np.maximum(hi, -1e30), 1e30), np.minimum(np.maximum(lo, -1e30), 1e30)
        if self.model is None:
            q = self.A.shape[1]
            self.model = daqp.Model()
            self.model.settings = {"primal_tol": max(tol, 1e-14), "eps_prox": 0.0}
            flag, _ = self.model.setup(np.eye(q), np.zeros(q), self.A, bu, bl, np.zeros(bu.size, dtype=c_int))
        else:
            if tol != self.tol:
                self.model.settings = {"primal_tol": max(tol, 1e-14)}
            flag = self.model.update(bupper=bu, blower=bl)
        self.tol = tol
        if flag < 0:
            self.model = None
            return None
        t, _, exitflag, _ = self.model.solve()
        if exitflag <= 0:
            self.model = None
            return None
        return t


def hierarchical_guess(levels: list[LevelRows], n: int, tol: float = 1e-7,
                       time_limit: float | None = None) -> tuple[np.ndarray | None, float, int]:
    """``(codes, seconds, iterations)``: an active-set guess for a cold start, the rows at or
    beyond a bound (within ``tol`` relative) at the answer of DAQP's own hierarchical mode on
    the same levels (each level soft, rows scaled by the square roots of their weights;
    ``time_limit`` in seconds), the time DAQP took to set up and solve and its iterations (a
    backend's work: the solution's ``backend_time_s`` and ``iterations`` count them).  That answer is approximate (its levels are
    weighted least squares with finite weights); only its active set is used, and
    :class:`Candidate` decides.  ``codes`` is ``None`` when DAQP fails or has no
    hierarchical mode."""
    from ctypes import c_int

    import daqp

    if not levels or not hasattr(daqp.Model, "soft_weights"):
        return None, 0.0, 0
    scale = [np.sqrt(rows.w) for rows in levels]
    bounds = _as_simple_bounds(levels[0], n)
    general = levels[1:] if bounds is not None else levels
    gscale = scale[1:] if bounds is not None else scale
    A = np.vstack([rows.M * d[:, None] for rows, d in zip(general, gscale)]) if general else np.zeros((0, n))
    lo = np.concatenate([rows.lo * d for rows, d in zip(general, gscale)]) if general else np.zeros(0)
    hi = np.concatenate([rows.hi * d for rows, d in zip(general, gscale)]) if general else np.zeros(0)
    sizes = [rows.M.shape[0] for rows in general]
    if bounds is not None:  # level 1 bounds every variable once: DAQP's simple bounds (far cheaper)
        lb, ub, _ = bounds
        lo, hi = np.concatenate([lb, lo]), np.concatenate([ub, hi])
        sizes = [n] + sizes
    bu, bl = np.minimum(hi, 1e30), np.maximum(lo, -1e30)
    breaks = np.cumsum(sizes).astype(np.intc)
    sense = np.zeros(bu.size, dtype=c_int)
    t0 = time.perf_counter()
    try:
        model = daqp.Model()
        model.settings = {"iter_limit": 50 * (bu.size + n), "time_limit": float(time_limit or 0.0)}
        flag, _ = model.setup(np.eye(n), np.zeros(n), np.ascontiguousarray(A), bu, bl, sense, break_points=breaks)
        if flag < 0:
            return None, time.perf_counter() - t0, 0
        rho = np.full(bu.size, model.settings["rho_soft"])
        model.soft_weights(rho_l=rho, rho_u=rho)
        model.update(sense=sense)
        x, _, exitflag, info = model.solve()
    except (RuntimeError, ValueError, TypeError):
        return None, time.perf_counter() - t0, 0
    seconds, iterations = time.perf_counter() - t0, int(info.get("iterations", 0))
    if exitflag <= 0 or not np.all(np.isfinite(x)):
        return None, seconds, iterations
    if bounds is not None:  # back to the rows of level 1 (in their order), then the others
        _, _, perm = bounds
        first = levels[0]
        A = np.vstack([first.M * scale[0][:, None], A])
        lo = np.concatenate([first.lo * scale[0], lo[n:]])
        hi = np.concatenate([first.hi * scale[0], hi[n:]])
    r = A @ x
    codes = np.zeros(bu.size, dtype=np.int8)
    with np.errstate(invalid="ignore"):
        codes[np.isfinite(lo) & (r <= lo + tol * (1.0 + np.abs(lo)))] = LOWER
        codes[(codes == 0) & np.isfinite(hi) & (r >= hi - tol * (1.0 + np.abs(hi)))] = UPPER
    return codes, seconds, iterations


def _as_simple_bounds(rows: LevelRows, n: int):
    """``(lb, ub, perm)`` when the level bounds every variable by exactly one row of one
    non-zero (row ``perm[j]`` bounds variable ``j``), else ``None``."""
    M = rows.M
    if M.shape[0] != n:
        return None
    nz = M != 0
    if not (np.count_nonzero(nz, axis=1) == 1).all():
        return None
    cols = np.argmax(nz, axis=1)
    if not distinct(cols):  # (n columns, one per row)
        return None
    g = M[np.arange(n), cols]
    perm = np.empty(n, dtype=int)
    perm[cols] = np.arange(n)
    gp = g[perm]
    lo, hi = rows.lo[perm], rows.hi[perm]
    lb = np.where(gp > 0, lo, hi) / gp
    ub = np.where(gp > 0, hi, lo) / gp
    return lb, ub, perm
