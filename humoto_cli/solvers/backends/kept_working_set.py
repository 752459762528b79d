"""A QP's answer on a guessed working set through a kept inverse Cholesky factor, taken only
when its KKT conditions hold (:class:`.kept_factor_backend.KeptFactorBackend`: a receding
horizon's step that keeps the last step's working set, as DAQP's own warm start does).

The QP ``min 1/2 yᵀ H y + gᵀ y  s.t.  l <= C y <= u,  lb <= y <= ub`` with ``H = Rᵀ R`` and
``R⁻¹`` kept.  A working set ``W`` holds some rows (general rows and bounds, a bound being the
row ``e_iᵀ``), stacked as ``E``, at targets ``b`` (their lower side, their upper side, or
``l = u``).  In ``v = R y`` (the least-distance form, ``h = R⁻ᵀ g``, ``X = E R⁻¹``)::

    min 1/2 vᵀ v + hᵀ v  s.t.  X v = b:    v = Xᵀ μ - h,   (X Xᵀ) μ = b + X h,   y = R⁻¹ v

one Cholesky of the ``|W| x |W|`` matrix ``X Xᵀ`` and a few products with ``R⁻¹``
(``O(|W| n² + n²)``, against ``O(m n²)`` for every row of the least-distance form and DAQP
after it).  ``H`` being positive definite, ``y`` is the QP's unique optimum when the KKT
conditions hold, and it is taken only when they are checked to hold on the answer:

* primal: every row and bound within ``Tolerances.rounding (1 + max |y|)`` (the criterion
  the least-distance answer is taken by), the working rows at their targets within
  ``rounding (1 + |b|)``;
* dual: ``μ >= 0`` for a row held at its lower side, ``μ <= 0`` at its upper side (rows with
  ``l = u`` either), within ``rounding (1 + max |μ|)``;
* stationarity: ``H y + g = Eᵀ μ`` within ``Tolerances.rounding (1 + max(|H| |y| + |g|)) sqrt(n)``
  (the polish certificate's, :func:`.polish.polish`: it holds by construction up to how far
  the kept ``R⁻¹`` is from ``H``'s; one 1e-10 away gives an answer 1e-9 away, refused).
  ``max(|H y| + |g|) (1 - 4 n ε)`` is at most ``max(|H| |y| + |g|)`` as computed (``|H y| <=
  |H| |y|``, each sum of ``n`` terms to a relative ``n ε``): a residual within the tolerance
  of that scale holds, and ``|H| |y|`` is computed only for one that does not (the same
  verdict).

Each test is made first against the tolerance of the scale 0 (``rounding``, ``rounding
sqrt(n)``; for the signs ``code · μ`` within ``rounding``, a side being its code or ``0``),
which a residual within it meets at every scale: the scales, and the sides, are computed only
for one that does not (the same verdicts).

The multipliers returned are in :class:`.QPResult`'s convention: ``-μ`` (negative at a lower
side), bounds then rows, zero off ``W``.  Activation codes (:mod:`.qp`): ``-1`` lower, ``+1``
upper, ``2`` equality (held only on a row whose sides are equal, as DAQP reads it), ``0`` off.
A :class:`WorkingSet` holds them as the indices of the held rows and their codes; the one
an answer ends on (:func:`answer`: the working rows with a non-zero multiplier, coded by its
sign) is the next step's guess as it is, decoded once.
"""

from __future__ import annotations

import math

import numpy as np

from ..qp import EQUALITY, QP
from ..tolerances import Tolerances

_EMPTY = np.zeros(0)
_EPS = float(np.finfo(float).eps)
_EMPTY_CODES = np.zeros(0, dtype=np.int8)


class WorkingSet:
    """The rows a working set holds: ``bounds`` and ``rows`` (indices of the bounds and of
    the general rows) with their activation codes ``bound_codes`` and ``row_codes``, of a
    QP of ``n`` variables and ``m`` general rows."""

    __slots__ = ("bounds", "bound_codes", "rows", "row_codes", "n", "m", "equalities")

    def __init__(self, bounds, bound_codes, rows, row_codes, n: int, m: int, equalities: bool = False) -> None:
        self.bounds, self.bound_codes, self.rows, self.row_codes = bounds, bound_codes, rows, row_codes
        self.n, self.m = n, m
        self.equalities = equalities  # whether a code is EQUALITY (else they are -1 and +1)

    @classmethod
    def of_codes(cls, row_codes: np.ndarray, bound_codes: np.ndarray) -> WorkingSet:
        """The working set of activation codes per general row and per bound."""
        rows, bounds = np.flatnonzero(row_codes), np.flatnonzero(bound_codes)
        held_rows, held_bounds = row_codes[rows], bound_codes[bounds]
        equalities = bool((held_rows == EQUALITY).any() or (held_bounds == EQUALITY).any())
        return cls(bounds, held_bounds, rows, held_rows, bound_codes.size, row_codes.size, equalities)

    def resized(self, n: int, k: int) -> WorkingSet:
        """For a QP of ``n`` variables whose first ``k`` are this one's first ``k`` and whose
        others are this one's last ones when fewer (a receding horizon's trailing variables,
        the DCM parametrisation's footsteps: the earliest leave at the front) or its others
        followed by new ones when more (new ones enter at the back): the bounds mapped so,
        those of variables that left dropped; the general rows as they are."""
        shift = min(n - self.n, 0)  # (fewer: the trailing ones aligned at the end)
        old = self.bounds
        keep = (old < k) | (old >= k - shift)
        bounds = old[keep]
        return WorkingSet(np.where(bounds < k, bounds, bounds + shift), self.bound_codes[keep], self.rows,
                          self.row_codes, n, self.m, self.equalities)


def _targets(held: np.ndarray, codes: np.ndarray, lo: np.ndarray, hi: np.ndarray, equalities: bool):
    """The rows ``held`` with ``codes`` as held (indices), their targets and their codes
    (:func:`_sides` gives their sides); ``None`` when a target is infinite (no such working
    set).  ``equalities``: whether a code may be ``EQUALITY``."""
    if not held.size:
        return held, _EMPTY, _EMPTY_CODES
    if equalities:  # (an equality code holds only a row whose sides are equal)
        keep = (codes != EQUALITY) | (lo[held] == hi[held])
        held, codes = held[keep], codes[keep]
    b = np.where(codes > 0, hi[held], lo[held])  # (upper: its upper side; equal sides: either)
    if not math.isfinite(b.sum()):  # (an infinite target, or finite ones beyond double precision: none taken)
        return None
    return held, b, codes


def _sides(held: np.ndarray, codes: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The sides of the rows ``held`` with ``codes`` (:func:`_targets`'): ``-1`` lower, ``+1``
    upper, ``0`` where both sides are equal."""
    return codes * (lo[held] != hi[held])


def answer(qp: QP, Rinv: np.ndarray, ws: WorkingSet, tol: Tolerances):
    """``(y, multipliers, final, outside)`` of ``qp`` on the working set ``ws``, ``Rinv`` the
    inverse of the upper Cholesky factor of ``qp.H``, ``final`` the working set of the
    multipliers' signs (:func:`codes_of`), ``outside`` the largest violation of a row or a
    bound at ``y`` (:meth:`.QP.infeasibility`, measured by the primal check); ``None`` unless
    the KKT conditions hold (see the module docstring) on finite ``y`` and multipliers."""
    rows_held = _targets(ws.rows, ws.row_codes, qp.l, qp.u, ws.equalities)
    bounds_held = _targets(ws.bounds, ws.bound_codes, qp.lb, qp.ub, ws.equalities)
    if rows_held is None or bounds_held is None:
        return None
    rows, b_rows, codes_rows = rows_held
    bounds, b, codes = bounds_held
    nb, nr = bounds.size, rows.size
    g = qp.g
    h = g @ Rinv  # R⁻ᵀ g
    if nr:  # X = E R⁻¹: the bounds' rows of R⁻¹ over the rows' C_W R⁻¹
        Cw = qp.C[rows]
        X = Cw @ Rinv
        if nb:
            X = np.concatenate([Rinv[bounds], X])
            b, codes = np.concatenate([b, b_rows]), np.concatenate([codes, codes_rows])
        else:
            b, codes = b_rows, codes_rows
    else:
        X = Rinv[bounds]
    if b.size:
        try:
            mu = np.linalg.solve(X @ X.T, b + X @ h)
        except np.linalg.LinAlgError:
            return None  # dependent working rows
        y = Rinv @ (mu @ X - h)
    else:
        mu, y = b, -(Rinv @ h)
    if not math.isfinite(y.sum() + mu.sum()):  # (a NaN passes every test below: each asks whether a residual is too large)
        return None
    # primal: the rows and the bounds, the working ones at their targets
    r = qp.C @ y
    n, m = y.size, r.size
    gaps = np.empty(2 * (n + m))  # lb - y, y - ub, l - r, r - u: the largest, 0 when none is positive
    np.subtract(qp.lb, y, out=gaps[:n])
    np.subtract(y, qp.ub, out=gaps[n:2 * n])
    np.subtract(qp.l, r, out=gaps[2 * n:2 * n + m])
    np.subtract(r, qp.u, out=gaps[2 * n + m:])
    outside = float(gaps.max(initial=0.0))
    if outside > tol.rounding * (1.0 + np.abs(y).max()):
        return None
    if b.size:
        held = (r[rows] if not nb else y[bounds] if not nr else np.concatenate([y[bounds], r[rows]])) - b
        rounding = tol.rounding
        if np.abs(held).max() > rounding and (np.abs(held) - rounding * np.abs(b)).max() > rounding:
            return None  # (|held| within the rounding is within rounding (1 + |b|): only then computed)
        # dual: the multipliers' signs (side -1 wants mu >= 0, side +1 mu <= 0; a side is its
        # code or 0, so that codes * mu within the rounding is sides * mu within rounding (1 + max |mu|))
        if (codes * mu).max() > rounding:
            side = np.concatenate([_sides(bounds, codes[:nb], qp.lb, qp.ub), _sides(rows, codes[nb:], qp.l, qp.u)])
            if (side * mu).max() > rounding * (1.0 + np.abs(mu).max()):
                return None
    # stationarity: H y + g = Eᵀ mu
    Hy = qp.H @ y
    residual = Hy + g
    if nr:
        residual -= mu[nb:] @ Cw
    if nb:
        residual[bounds] -= mu[:nb]
    if not stationary(qp, y, Hy, residual, tol):
        return None
    lam = -mu
    multipliers = np.zeros(n + m)
    if nb:
        multipliers[bounds] = lam[:nb]
    if nr:
        multipliers[n + rows] = lam[nb:]
    codes = codes_of(lam)
    if codes.all():  # (every working row's multiplier non-zero: the same rows)
        final = WorkingSet(bounds, codes[:nb], rows, codes[nb:], n, qp.m)
    else:
        kept = codes != 0
        final = WorkingSet(bounds[kept[:nb]], codes[:nb][kept[:nb]], rows[kept[nb:]], codes[nb:][kept[nb:]], n, qp.m)
    return y, multipliers, final, outside


def stationary(qp: QP, y: np.ndarray, Hy: np.ndarray, residual: np.ndarray, tol: Tolerances) -> bool:
    """Whether the residual of ``qp``'s stationarity at ``y``, ``H y + g`` less the working
    rows' part (``Hy = H y``), is within ``Tolerances.rounding (1 + max(|H| |y| + |g|))
    sqrt(n)`` (see the module docstring: no scale computed for a residual within
    ``rounding sqrt(n)``, ``|H| |y|`` only for one beyond the tolerance of the lower scale
    ``max(|H y| + |g|) (1 - 4 n ε)``)."""
    worst, root_n, g = float(np.abs(residual).max(initial=0.0)), math.sqrt(max(qp.n, 1)), qp.g
    if worst <= tol.rounding * root_n:  # (within the tolerance of any scale: no scale computed)
        return True
    lower = float((np.abs(Hy) + np.abs(g)).max(initial=0.0)) * (1.0 - 4.0 * qp.n * _EPS)
    if worst <= tol.rounding * (1.0 + lower) * root_n:
        return True
    return worst <= tol.rounding * (1.0 + float((np.abs(qp.H) @ np.abs(y) + np.abs(g)).max(initial=0.0))) * root_n


def codes_of(multipliers: np.ndarray) -> np.ndarray:
    """Activation codes of an active-set answer's multipliers (:class:`.QPResult`'s sign:
    negative at a lower side): its final working set, ``-1`` lower, ``+1`` upper, ``0`` off."""
    return np.sign(multipliers).astype(np.int8)
