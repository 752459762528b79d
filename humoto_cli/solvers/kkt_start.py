"""A hot-start candidate in one KKT solve, when the guessed active set allows it.

The lexicographic answer of a guessed active set (:mod:`.hot_start`) is found level by level
through null spaces, one factorisation per level, kept for the next solve.  In a receding
horizon whose matrices change at every step (WPG v.04's terminal constraint on its own
level: the preview moves the footstep columns) none is reused, and when the guess has this
shape the same point is the answer of one equality-constrained least-squares problem:

* the leading levels' working rows are simple (one non-zero each, on distinct columns): they
  fix those columns, ``x_c = b / g``;
* the working rows of the other levels above the last (``A x = b_A``, over the free columns
  ``F``) are fewer than ``|F|``;
* the last level's working rows ``B`` (weights ``W``, targets ``b``) have
  ``H = B_F' W B_F`` positive definite and well conditioned (Cholesky pivots above
  :data:`CONDITIONED` times the largest and :data:`FULL_RANK` times the largest weighted row
  norm).

Then, when ``A_F`` has full row rank, the levels above the last hold their working rows
exactly and the last one is the unique minimiser of ``|W^1/2 (B x - b)|^2`` over them:
``[H A_F'; A_F 0] [dz; mu] = [B_F' W r; b_A - A x]`` (``r = b - B x``, ``x_F += dz``): one
Cholesky (the test), the inverse of the KKT matrix and a solve by it refined once
(:class:`_Kkt`).  Those depend on the matrices, the free columns and the rows above only:
when the last level's rows and weights are read-only arrays (a compiled structure's, which
a receding horizon hands again at every step of the same phase of the walk) they are kept
with them (:mod:`.derived`), and a step whose fixed columns and rows above repeat only forms
the right-hand side.  That is the point the level-by-level construction gives (the same
unique optimum, to rounding).  Rank is not assumed: the certificate decides.

The certificate (:meth:`Direct.certify`) is that of :class:`.hot_start.Candidate` with other
multipliers: a level above the last passes with zero multipliers (its gradient within the
stationarity tolerance: its working rows hold), the last one with ``2 mu`` for ``A`` and, for
the fixed columns, what the gradient leaves there; the signs of retained rows at a bound as
there.  Where those multipliers are the only ones (a level with no working rows above it,
or the last level with ``A_F`` of full row rank: the KKT matrix is then regular), a level
that fails fails level by level too and the solve goes on from it; elsewhere the
level-by-level construction decides.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.task import violation
from .level_qp import LevelRows
from .qp import UPPER
from .derived import ByIdentity
from .tolerances import Tolerances, row_weights, weights_within

#: Normal equations count as full rank when their Cholesky pivots stay above this (relative
#: to the largest, or to the largest weighted row norm); QR and SVD take over below.
FULL_RANK = 1e-6

#: The one solve is for a well-conditioned ``H`` only: Cholesky pivots above this times the
#: largest (a condition number below about 1e6).  Its answer then matches the level-by-level
#: one to rounding; worse-conditioned ones go level by level, whose reduced Hessian
#: ``Z' H Z`` is conditioned no worse (WPG v.04's terminal level: ``H`` of condition 3e3).
CONDITIONED = 1e-3


def targets(rows: LevelRows, E: np.ndarray, side: np.ndarray) -> np.ndarray:
    """The values working rows ``E`` are held at: their upper bound where ``side`` is
    :data:`UPPER`, else their lower one (equality rows: ``lo == hi``; all the rows: ``lo``
    itself, not a copy)."""
    if not np.count_nonzero(side):  # (cheaper than side.any())
        return rows.lo if E.size == rows.lo.size else rows.lo[E]
    return np.where(side == UPPER, rows.hi[E], rows.lo[E])


def held_rows(rows: LevelRows, E: np.ndarray) -> np.ndarray:
    """``M[E]`` (``M`` itself, not a copy, when ``E`` is every row: :func:`.hot_start.working_rows`
    gives them in order)."""
    return rows.M if E.size == rows.M.shape[0] else rows.M[E]


def classify(r: np.ndarray, v: np.ndarray, b: np.ndarray, side: np.ndarray, tol: Tolerances):
    """Masks over working rows with values ``r``, violations ``v``, held at ``b`` (the
    bound of their ``side``, :func:`targets`): ``free`` for pinned rows (equalities, rows
    violated beyond ``tol.pin``), ``at_lo``/``at_hi`` for retained rows at the bound they
    were guessed at (``r - lo``, or ``hi - r``, at most ``tol.rounding (1 + |bound|)``);
    with ``inside`` (the other retained rows, as floats) and ``wrong_sign`` (``nu *
    wrong_sign > 0``: the wrong sign)."""
    free = (side == 0) | (np.abs(v) > tol.pin * (1.0 + np.abs(r)))
    up = side == UPPER
    d = r - b  # (finite: a row held at a bound has that bound finite)
    at = (np.where(up, -d, d) <= tol.rounding * (1.0 + np.abs(b))) & ~free
    at_lo, at_hi = at & ~up, at & up  # (at excludes the free rows, those of side 0 among them)
    inside = (~free & ~at).astype(float)
    return free, at_lo, at_hi, inside, at_lo.astype(float) - at_hi


def signs_hold(nu: np.ndarray, wrong_sign: np.ndarray, inside: np.ndarray, tol: Tolerances,
               largest: float | None = None) -> bool:
    """Multipliers ``nu`` of working rows: any for pinned rows, of the right sign at the
    bound a retained row touches (``<= 0`` at a lower bound, ``>= 0`` at an upper one, as in
    the polish), zero strictly inside; to ``tol.rounding (1 + max |nu|)`` (``largest``: that
    maximum when ``nu`` is part of the multipliers)."""
    if nu.size == 0:
        return True
    a = np.abs(nu)
    dual_tol = tol.rounding * (1.0 + (float(a.max()) if largest is None else largest))
    return float((nu * wrong_sign).max()) <= dual_tol and float((a * inside).max()) <= dual_tol


def held_signs_hold(r: np.ndarray, v: np.ndarray, b: np.ndarray, side: np.ndarray, nu: np.ndarray, tol: Tolerances,
                    largest: float) -> bool:
    """:func:`signs_hold` of the multipliers ``nu`` of working rows (as :func:`classify`
    takes them; ``largest``: the largest ``|nu|`` of all the multipliers).  Rows within
    ``tol.rounding (1 + |b|)`` of the bound ``b`` they are held at (a fixed column's: by
    construction) are at it and, with ``tol.pin >= 2 tol.rounding``, not pinned (their
    violation is at most that); equality rows (side 0) are free whatever their values:
    when every row is one or the other, the test reduces to the sides' signs,
    ``side nu >= -tol.rounding (1 + largest)`` (an equality row's term is zero)."""
    if tol.pin >= 2.0 * tol.rounding and tol.rounding <= 0.5 and \
            bool(((np.abs(r - b) <= tol.rounding * (1.0 + np.abs(b))) | (side == 0)).all()):
        return float((nu * side).min()) >= -tol.rounding * (1.0 + largest)  # (wrong_sign = -side, nothing inside)
    _, _, _, inside, wrong_sign = classify(r, v, b, side, tol)
    return signs_hold(nu, wrong_sign, inside, tol, largest)


def stationarity_tolerance(M: np.ndarray, w: np.ndarray, v: np.ndarray, r: np.ndarray, abs_x: np.ndarray,
                           tol: Tolerances, absM: np.ndarray | None = None) -> float:
    """What the gradient ``M' 2 w v`` of a level (rows ``M``, values ``r``, violations ``v``)
    plus multiplier terms may leave: ``tol.rounding`` scaled by the magnitude of its terms
    (``|H| |y| + |g|`` of the level QP) and ``sqrt(n)`` (the polish's test)."""
    if absM is None:
        absM = np.abs(M)
    mags = absM.T @ (2.0 * w * (absM @ abs_x + np.abs(r - v)))
    return tol.rounding * (1.0 + float(mags.max(initial=0.0))) * math.sqrt(max(abs_x.size, 1))


def _within(residual: float, floor: float, rows: LevelRows, v, r, abs_x, tol: Tolerances) -> bool:
    """Whether a stationarity ``residual`` of level ``rows`` is within
    :func:`stationarity_tolerance` (which is at least ``floor``: below it, not computed)."""
    return residual <= floor or residual <= stationarity_tolerance(rows.M, rows.w, v, r, abs_x, tol)


#: the KKT matrices kept (:class:`_Kkt`, about ``2 (n + m_A)^2`` numbers each: 1.3 MB at WPG
#: v.04's 36 variables): a receding horizon's compiled structures repeat their levels with
#: the phase of the walk, the free columns with the active bounds (WPG v.04's terminal
#: constraint on its own level: 27 distinct in a 74-step walk)
KKTS_KEPT = 64
_KKTS = ByIdentity(KKTS_KEPT)


class _Kkt:
    """What the one solve depends on besides its right-hand side: the last level's working
    rows ``B = M_E[:, F]`` (weights ``W``) and the rows ``A`` (over ``F``) held above.
    ``K``: the KKT matrix
    ``[H A'; A 0]`` (``H = B' W B`` itself without ``A``), ``inverse`` its inverse, ``None``
    when ``H`` fails the rank test (Cholesky pivots above :data:`FULL_RANK` times the largest
    weighted row norm and :data:`CONDITIONED` times the largest pivot) or ``K`` is singular.
    A solve is ``K^-1 rhs`` refined once (:func:`refined_solve`); the certificate checks
    the answer whatever it is.  The numbers depend on those of the rows alone, whether kept or made anew."""

    __slots__ = ("K", "inverse")

    def __init__(self, ME: np.ndarray, w: np.ndarray, F: np.ndarray, MA: np.ndarray | None) -> None:
        self.K = self.inverse = None
        B = ME[:, F]
        H = (B * w[:, None]).T @ B
        scale = max(1.0, float(np.sqrt(row_weights(ME, w).max(initial=0.0))))  # the largest |D_i M_i|
        try:
            pivots = np.diagonal(np.linalg.cholesky(H))
        except np.linalg.LinAlgError:
            return
        low, high = float(pivots.min()), float(pivots.max())
        if not (low > FULL_RANK * scale and low > CONDITIONED * high):
            return
        if MA is None:
            K = H
        else:
            d, mA = F.size, MA.shape[0]
            K = np.zeros((d + mA, d + mA))
            K[:d, :d] = H
            A = MA[:, F]
            K[:d, d:] = A.T
            K[d:, :d] = A
        try:
            self.inverse = np.linalg.inv(K)
        except np.linalg.LinAlgError:
            return
        self.K = K

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """``K^-1 rhs``, refined once (:func:`refined_solve`)."""
        return refined_solve(self.inverse, self.K, rhs)


def refined_solve(inverse: np.ndarray, K: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``K^-1 rhs`` by a kept ``inverse`` of ``K`` with one step of iterative refinement,
    ``s + K^-1 (rhs - K s)`` for ``s = K^-1 rhs``: a residual of the order of rounding in
    ``|K| |s|`` (as a backward-stable factorisation's solve gives) while ``cond(K) eps`` is
    small, for three products instead of a factorisation."""
    s = inverse @ rhs
    return s + inverse @ (rhs - K @ s)


class Direct:
    """The candidate of one KKT solve (see the module docstring): ``x``, or ``None`` from
    :meth:`build` when the guess does not have the shape."""

    __slots__ = ("levels", "tol", "x", "held", "fixed", "MA", "nuA", "equalities", "free")

    @classmethod
    def build(cls, levels: list[LevelRows], x0: np.ndarray, works: list, tol: Tolerances) -> Direct | None:
        """The candidate of the working rows ``works`` (:func:`.hot_start.working_rows` of
        each level) from ``x0`` (the free columns' start: only the answer's least-norm
        choice would depend on it, and there is none), or ``None`` when the guess does not
        have the shape, ``H`` fails its rank test or the solve fails."""
        n = x0.size
        # fixed columns and the rows of A: fewer than the free columns when fewer than n in all
        if len(levels) < 2 or works[-1] is None or sum(w[0].size for w in works[:-1] if w is not None) >= n:
            return None
        x = np.array(x0, dtype=float)
        free = np.ones(n, dtype=bool)
        fixed = []  # (cols, gains) of the leading simple levels
        held, general, bA = [], [], []  # held: (level, E, side, targets) of every working row above the last
        for j in range(len(levels) - 1):
            work = works[j]
            if work is None:
                continue
            E, side = work
            rows = levels[j]
            ME, b = held_rows(rows, E), targets(rows, E, side)
            held.append((j, E, side, b))
            if not general and np.count_nonzero(ME) == E.size:
                gains = ME.sum(axis=1)  # (of a row of one non-zero: that one, exactly)
                if gains.all():  # no row without a non-zero: one in each
                    pos = np.argmax(ME != 0, axis=1)
                    if (not fixed or free[pos].all()) and len(set(pos.tolist())) == pos.size:
                        x[pos] = b / gains
                        free[pos] = False
                        fixed.append((pos, gains))
                        continue
            general.append(ME)
            bA.append(b)
        F = np.flatnonzero(free)
        d = F.size
        MA = np.vstack(general) if len(general) > 1 else (general[0] if general else None)
        mA = 0 if MA is None else MA.shape[0]
        if d == 0 or mA >= d:
            return None
        last = levels[-1]
        E, side = works[-1]
        every = E.size == last.w.size
        ME, w = held_rows(last, E), (last.w if every else last.w[E])
        if every:  # kept with read-only rows and weights, for these free columns and rows above
            kkt = _KKTS.derive((last.M, last.w), lambda: _Kkt(ME, w, F, MA),
                               (F.tobytes(), None if MA is None else MA.tobytes()))
        else:
            kkt = _Kkt(ME, w, F, MA)
        if kkt.inverse is None:
            return None
        g = ((w * (targets(last, E, side) - ME @ x)) @ ME)[F]  # B' W r
        rhs = g if MA is None else np.concatenate([g, (np.concatenate(bA) if len(bA) > 1 else bA[0]) - MA @ x])
        sol = kkt.solve(rhs)
        if not math.isfinite(sol.sum()):  # (a NaN or an infinity, or numbers that overflow)
            return None
        self = cls()
        x[F] += sol[:d]
        self.nuA = 2.0 * sol[d:]  # the multipliers of the certificate's gradient M' 2 w v
        self.levels, self.tol, self.x, self.held, self.fixed, self.MA, self.free = levels, tol, x, held, fixed, MA, F
        # the levels of equality rows only (every row held, at no bound side): v = r - lo
        self.equalities = [w is not None and w[0].size == rows.lo.size and not np.count_nonzero(w[1])
                           for w, rows in zip(works, levels)]
        return self

    def weights_ok(self, ratio: float) -> bool:
        """Whether every level's effective row weights ``w |M_i|^2`` span at most ``ratio``."""
        return weights_within([(rows.M, rows.w) for rows in self.levels], ratio)

    def certify(self) -> tuple[int, list[np.ndarray], bool]:
        """``(k, values, final)``: the number of leading levels certified optimal at ``x``,
        each level's row values ``M x``, and whether the level-by-level certificate would
        stop at the same level (the answer is the unique one and so are the multipliers of
        level ``k``: it has no working rows above it, or it is the last level, with ``A``
        of full row rank; else it might find other multipliers)."""
        x, tol, levels = self.x, self.tol, self.levels
        values = [rows.M @ x for rows in levels]
        equalities = self.equalities
        viols = [r - rows.lo if eq else violation(r, rows.lo, rows.hi) for r, rows, eq in zip(values, levels, equalities)]
        abs_x = np.abs(x)
        floor = tol.rounding * math.sqrt(max(x.size, 1))  # the least stationarity tolerance
        last = len(levels) - 1
        for k, rows in enumerate(levels):
            v = viols[k]
            if not np.count_nonzero(v):
                continue  # every row holds: the level's optimum (zero) is attained
            grad = rows.M.T @ (2.0 * rows.w * v)
            if k < last:
                # zero multipliers: the working rows hold, the gradient is rounding
                if not _within(float(np.abs(grad).max()), floor, rows, v, values[k], abs_x, tol):
                    return k, values, (not self.held or self.held[0][0] >= k) and self._unique()
                continue
            G = grad if self.MA is None else grad + self.MA.T @ self.nuA
            nu = []
            for cols, gains in self.fixed:
                nu.append(-G[cols] / gains)
                G[cols] = 0.0
            nu.append(self.nuA)
            if not _within(float(np.abs(G).max()), floor, rows, v, values[k], abs_x, tol) or \
                    not self._signs_hold(np.concatenate(nu), values, viols):
                return k, values, self._unique()
        return len(levels), values, True

    def _unique(self) -> bool:
        """Whether ``A`` over the free columns has full row rank (the Cholesky pivots of
        ``A_F A_F'`` above :data:`FULL_RANK` times the largest): with ``H`` positive
        definite, the KKT matrix is regular, the answer and the multipliers unique."""
        if self.MA is None:
            return True
        A = self.MA[:, self.free]
        try:
            pivots = np.diagonal(np.linalg.cholesky(A @ A.T))
        except np.linalg.LinAlgError:
            return False
        return bool(pivots.min() > FULL_RANK * pivots.max())

    def _signs_hold(self, nu: np.ndarray, values, viols) -> bool:
        """:func:`held_signs_hold` over the working rows above the last (the fixed columns'
        rows first, then ``A``'s, as ``nu``), for the levels that hold rows at a bound (the
        multipliers of equality rows are free)."""
        parts, at = [], 0
        for j, E, side, b in self.held:
            if side.any():
                parts.append((values[j][E], viols[j][E], b, side, nu[at:at + E.size]))
            at += E.size
        if not parts:
            return True
        r, v, b, side, part = (np.concatenate(p) if len(parts) > 1 else p[0] for p in zip(*parts))
        return held_signs_hold(r, v, b, side, part, self.tol, float(np.abs(nu).max()))
