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

The multipliers returned are in :class:`.QPResult`'s convention: ``-μ`` (negative at a lower
side), bounds then rows, zero off ``W``.  Activation codes (:mod:`.qp`): ``-1`` lower, ``+1``
upper, ``2`` equality (held only on a row whose sides are equal, as DAQP reads it), ``0`` off.
"""

from __future__ import annotations

import math

import numpy as np

from ..qp import EQUALITY, QP, UPPER
from ..tolerances import Tolerances

_EMPTY = np.zeros(0)
_EMPTY_CODES = np.zeros(0, dtype=np.int8)


def _held(codes: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """The rows ``codes`` hold (indices), their targets and their sides (``-1`` lower, ``+1``
    upper, ``0`` both sides equal); ``None`` when a target is infinite (no such working set)."""
    rows = np.flatnonzero(codes)
    if not rows.size:
        return rows, _EMPTY, _EMPTY_CODES
    side, lo, hi = codes[rows], lo[rows], hi[rows]
    eq = lo == hi
    if (side == EQUALITY).any():  # (an equality code holds only a row whose sides are equal)
        rows, side, lo, hi, eq = (a[(side != EQUALITY) | eq] for a in (rows, side, lo, hi, eq))
    b = np.where(side == UPPER, hi, lo)
    if not np.isfinite(b).all():
        return None
    if eq.any():
        side = np.where(eq, 0, side)
    return rows, b, side


def working_set_answer(qp: QP, Rinv: np.ndarray, row_codes: np.ndarray, bound_codes: np.ndarray,
                       tol: Tolerances) -> tuple[np.ndarray, np.ndarray] | None:
    """``(y, multipliers)`` of ``qp`` on the working set of ``row_codes`` (its general rows)
    and ``bound_codes`` (its bounds), ``Rinv`` the inverse of the upper Cholesky factor of
    ``qp.H``; ``None`` unless the KKT conditions hold (see the module docstring) on finite ``y`` and multipliers."""
    rows_held = _held(row_codes, qp.l, qp.u)
    bounds_held = _held(bound_codes, qp.lb, qp.ub)
    if rows_held is None or bounds_held is None:
        return None
    rows, b_rows, side_rows = rows_held
    bounds, b_bounds, side_bounds = bounds_held
    n, nb = qp.n, bounds.size
    Cw = qp.C[rows]
    if not rows.size:  # (bounds alone: their rows of R⁻¹)
        X, b, side = Rinv[bounds], b_bounds, side_bounds
    elif nb:
        X = np.vstack([Rinv[bounds], Cw @ Rinv])
        b, side = np.concatenate([b_bounds, b_rows]), np.concatenate([side_bounds, side_rows])
    else:
        X, b, side = Cw @ Rinv, b_rows, side_rows
    h = Rinv.T @ qp.g
    if b.size:
        try:
            mu = np.linalg.solve(X @ X.T, b + X @ h)
        except np.linalg.LinAlgError:
            return None  # dependent working rows
        y = Rinv @ (X.T @ mu - h)
    else:
        mu, y = b, -(Rinv @ h)
    if not math.isfinite(y.sum() + mu.sum()):  # (a NaN passes every test below: each asks whether a residual is too large)
        return None
    # primal: the rows and the bounds, the working ones at their targets
    r = qp.C @ y
    if max((qp.l - r).max(initial=0.0), (r - qp.u).max(initial=0.0), (qp.lb - y).max(), (y - qp.ub).max()) \
            > tol.rounding * (1.0 + np.abs(y).max()):
        return None
    if b.size:
        held = np.concatenate([y[bounds], r[rows]]) if rows.size and nb else (r[rows] if rows.size else y[bounds])
        if (np.abs(held - b) > tol.rounding * (1.0 + np.abs(b))).any():
            return None
        # dual: the multipliers' signs (side -1 wants mu >= 0, side +1 mu <= 0)
        if ((side * mu) > tol.rounding * (1.0 + np.abs(mu).max())).any():
            return None
    # stationarity: H y + g = Eᵀ mu
    residual = qp.H @ y + qp.g
    if rows.size:
        residual -= Cw.T @ mu[nb:]
    if nb:
        residual[bounds] -= mu[:nb]
    if np.abs(residual).max() > tol.rounding * (1.0 + float((np.abs(qp.H) @ np.abs(y) + np.abs(qp.g)).max())) \
            * np.sqrt(max(n, 1)):
        return None
    multipliers = np.zeros(n + qp.m)
    multipliers[bounds] = -mu[:nb]
    multipliers[n + rows] = -mu[nb:]
    return y, multipliers


def codes_of(multipliers: np.ndarray) -> np.ndarray:
    """Activation codes of an active-set answer's multipliers (:class:`.QPResult`'s sign:
    negative at a lower side): its final working set, ``-1`` lower, ``+1`` upper, ``0`` off."""
    return np.sign(multipliers).astype(np.int8)
