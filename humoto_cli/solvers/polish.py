"""Exact polishing of an approximate QP solution, with an optimality certificate.

An interior-point answer, or an active-set answer of a regularised QP, is close to an optimum
but not on it.  Starting from the rows and bounds active at ``y`` (a primal gap below a
tolerance), the optimum of the QP restricted to that working set solves the KKT system

    [ H   Cw' ] [ y ]   [ -g ]
    [ Cw  0   ] [ l ] = [ bw ]

which may be singular (a PSD ``H``, dependent rows) but is consistent.  It is solved for the
step from ``y``: by LU when that is well conditioned, else by the null-space method, so that
along flat directions the face optimum stays next to ``y`` instead of jumping away.  The working set is then corrected the way a
primal active-set method would: the most violated constraint outside it is added, or a
constraint whose multiplier has the wrong sign is dropped, and the system is solved again.

Certificate: with ``H y + g + Cw' lam = 0``, a constraint at its upper bound needs
``lam >= 0``, one at its lower bound ``lam <= 0`` (equalities are free).  At a degenerate
point the least-squares multipliers may have wrong signs although valid ones exist, so the
signs are checked with a non-negative least-squares fit before a constraint is dropped.
A point that is feasible and has valid multipliers satisfies the KKT conditions of the
convex QP: it is a global optimum, exact to rounding.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls

from .qp import EQUALITY, INACTIVE, LOWER, QP, UPPER
from .tolerances import Tolerances


def polish(qp: QP, y: np.ndarray, tol: Tolerances, duals: tuple[np.ndarray, np.ndarray] | None = None,
           max_rounds: int | None = None) -> tuple[np.ndarray | None, bool]:
    """``(yp, certified)``: a certified optimum near ``y``, or the best feasible face
    optimum found that is no worse than ``y`` (uncertified), or ``(None, False)``.

    The first working set holds the constraints whose primal gap is below ``tol.active``
    and, given ``duals`` (multipliers of the lower and upper sides), those whose multiplier
    exceeds their gap (the usual identification rule for interior-point answers).  The
    certificate holds to ``tol.rounding`` (feasibility, stationarity, multiplier signs).
    Each round adds or drops one constraint; ``max_rounds`` defaults to 12 plus the number
    of rows and bounds (an active-set method may have to change each of them; a working set
    with 13 wrong multipliers was met in Pepper's closed loop)."""
    n = qp.n
    rows, bnds = qp.activation(y, tol.active)
    codes = np.concatenate([rows, bnds])
    Call = np.vstack([qp.C, np.eye(n)])
    lo_all, hi_all = np.concatenate([qp.l, qp.lb]), np.concatenate([qp.u, qp.ub])
    if duals is not None:
        r = Call @ y
        with np.errstate(invalid="ignore"):
            lower = np.isfinite(lo_all) & (duals[0] > np.maximum(r - lo_all, tol.rounding))
            upper = np.isfinite(hi_all) & (duals[1] > np.maximum(hi_all - r, tol.rounding))
        free = codes == INACTIVE
        codes[free & lower] = LOWER
        codes[free & upper & ~lower] = UPPER
    f_ref = qp.objective(y)
    scale = 1.0 + max(np.max(np.abs(y), initial=0.0),
                      np.max(np.abs(np.where(np.isfinite(lo_all), lo_all, 0.0)), initial=0.0),
                      np.max(np.abs(np.where(np.isfinite(hi_all), hi_all, 0.0)), initial=0.0))
    ftol = tol.rounding * scale
    fallback = None
    stat_scale = 1.0 + float(np.max(np.abs(qp.H) @ np.abs(y) + np.abs(qp.g), initial=0.0))
    stat_tol = tol.rounding * stat_scale * np.sqrt(max(n, 1))  # rounding level of H y + g
    for _ in range(12 + qp.m + n if max_rounds is None else max_rounds):
        on = codes != INACTIVE
        Cw = Call[on]
        bw = np.where(codes[on] == LOWER, lo_all[on], hi_all[on])  # EQUALITY: lo == hi
        sol = _face_optimum(qp.H, qp.g, Cw, bw, y, stat_tol, tol)
        if sol is None:
            return fallback, False
        yp, lam, flat = sol
        r = Call @ yp
        viol = np.maximum(lo_all - r, r - hi_all)
        viol[on] = 0.0
        worst = int(np.argmax(viol)) if viol.size else 0
        if viol.size and viol[worst] > ftol:
            codes[worst] = LOWER if lo_all[worst] - r[worst] > r[worst] - hi_all[worst] else UPPER
            continue
        if flat is not None:
            # a descent direction without curvature: move to the first blocking constraint
            rate = Call @ flat
            with np.errstate(divide="ignore", invalid="ignore"):
                to_hi = np.where((rate > 0) & ~on, (hi_all - r) / rate, np.inf)
                to_lo = np.where((rate < 0) & ~on, (lo_all - r) / rate, np.inf)
            steps = np.minimum(to_hi, to_lo)
            block = int(np.argmin(steps))
            if not np.isfinite(steps[block]):
                return fallback, False  # unbounded along the face
            y = yp + max(steps[block], 0.0) * flat
            codes[block] = UPPER if to_hi[block] <= to_lo[block] else LOWER
            continue
        kinds = codes[on]
        dual_tol = tol.rounding * (1.0 + np.max(np.abs(lam), initial=0.0))
        wrong = ((kinds == UPPER) & (lam < -dual_tol)) | ((kinds == LOWER) & (lam > dual_tol))
        grad = qp.H @ yp + qp.g
        stationary = np.max(np.abs(grad + Cw.T @ lam), initial=0.0) <= stat_tol
        if (stationary and not wrong.any()) or _signed_multipliers_exist(grad, Cw, kinds, stat_tol):
            return yp, True  # KKT: the global optimum (better than an infeasible input, too)
        if qp.objective(yp) > f_ref + tol.descent * (1.0 + abs(f_ref)):
            return fallback, False  # the working set went astray: no better than the input
        fallback = yp
        if not wrong.any():
            return fallback, False
        idx = np.flatnonzero(on)
        drop = idx[np.argmax(np.where(wrong, np.abs(lam), -1.0))]
        codes[drop] = INACTIVE
    return fallback, False


def _face_optimum(H, g, Cw, bw, y0, stat_tol, tol: Tolerances) -> tuple[np.ndarray, np.ndarray, np.ndarray | None] | None:
    """``(y, lam, flat)`` for the face of the working set, as the step from ``y0``:
    ``y`` its optimum, ``lam`` the multipliers, ``flat`` a descent direction along which
    the objective has no curvature (then the face has no optimum and ``y`` is only the best
    point of its curved part), or ``None`` if the system is inconsistent."""
    n, k = g.size, Cw.shape[0]
    K = np.zeros((n + k, n + k))
    K[:n, :n] = H
    K[:n, n:] = Cw.T
    K[n:, :n] = Cw
    rhs = np.concatenate([-(H @ y0 + g), bw - Cw @ y0])
    residual_tol = tol.kkt_residual * (1.0 + np.max(np.abs(rhs), initial=0.0)) * max(1.0, np.max(np.abs(K), initial=0.0))
    # The input is near-optimal, so the step to the face optimum is small.  A large step
    # means that K is (nearly) singular and noise was amplified along its near-flat
    # directions: then use the null-space method.
    small = tol.polish_step * (1.0 + np.max(np.abs(y0), initial=0.0))
    try:  # LU: cheap and right when K is well conditioned
        sol = np.linalg.solve(K, rhs)
        if np.all(np.isfinite(sol)) and np.max(np.abs(K @ sol - rhs), initial=0.0) <= residual_tol \
                and np.max(np.abs(sol[:n]), initial=0.0) <= small:
            return y0 + sol[:n], sol[n:], None
    except np.linalg.LinAlgError:
        pass
    return _face_optimum_nullspace(H, g, Cw, bw, y0, stat_tol, tol)


def _face_optimum_nullspace(H, g, Cw, bw, y0, stat_tol, tol: Tolerances):
    """The null-space method: first the step that satisfies the working set (``Cw d =
    bw - Cw y0``, minimum norm, dependent rows dropped by the SVD), then the best step within
    ``null(Cw)`` on the curved directions of the reduced Hessian; on its flat directions
    a remaining gradient gives the descent direction ``flat``.  Unlike a truncated solve of
    the whole KKT matrix this never trades the working set's equalities against
    stationarity."""
    n = g.size
    if Cw.shape[0]:
        U, s, Vt = np.linalg.svd(Cw, full_matrices=True)
        rank = int(np.sum(s > tol.polish_rank * max(1.0, s[0])))
        d = Vt[:rank].T @ ((U[:, :rank].T @ (bw - Cw @ y0)) / s[:rank])
        N = Vt[rank:].T
    else:
        d, N = np.zeros(n), np.eye(n)
    flat = None
    if N.shape[1]:
        ev, Q = np.linalg.eigh(N.T @ H @ N)
        curved = ev > tol.flat * max(1.0, float(np.max(np.abs(ev), initial=0.0)))  # flat: zero to rounding
        rg = N.T @ (H @ (y0 + d) + g)  # reduced gradient
        Qc = Q[:, curved]
        d = d - N @ (Qc @ ((Qc.T @ rg) / ev[curved]))
        gf = Q[:, ~curved].T @ (N.T @ (H @ (y0 + d) + g))
        if gf.size and np.max(np.abs(gf)) > stat_tol:
            flat = -(N @ (Q[:, ~curved] @ gf))
            flat /= np.max(np.abs(flat))
    y = y0 + d
    if Cw.shape[0] and np.max(np.abs(Cw @ y - bw)) > tol.kkt_residual * (1.0 + np.max(np.abs(bw))):
        return None  # the working set is inconsistent
    lam = np.linalg.lstsq(Cw.T, -(H @ y + g), rcond=None)[0] if Cw.shape[0] else np.zeros(0)
    return y, lam, flat


def _signed_multipliers_exist(grad: np.ndarray, Cw: np.ndarray, kinds: np.ndarray, tol: float) -> bool:
    """Whether ``grad + Cw' lam = 0`` has a solution with the right signs, up to ``tol``
    (an NNLS fit: upper-bound multipliers >= 0, lower-bound ones <= 0, equality ones free)."""
    eq = kinds == EQUALITY
    B = np.hstack([Cw[eq].T, -Cw[eq].T, Cw[kinds == UPPER].T, -Cw[kinds == LOWER].T])
    if B.shape[1] == 0:
        return bool(np.max(np.abs(grad), initial=0.0) <= tol)
    mu, _ = nnls(B, -grad, maxiter=20 * B.shape[1])
    return bool(np.max(np.abs(grad + B @ mu), initial=0.0) <= tol)
