"""Exact polishing of an approximate QP solution on its active set.

An interior-point answer, or an active-set answer of a regularised QP, is close to an optimum
but not on it.  Given the rows and bounds active at ``y`` (a primal gap below a tolerance),
the optimum of the QP restricted to that face solves the KKT system

    [ H   Ca' ] [ y ]   [ -g ]
    [ Ca  0   ] [ l ] = [ ba ]

which may be singular (a PSD ``H``, dependent active rows) but is consistent: its
least-squares solution is a stationary point of the face.  It is accepted only if it is
feasible for every row and bound and no worse than ``y``, so polishing never makes an answer
worse; it makes the objective exact to rounding when the active set is right.

The multipliers certify optimality: with ``H y + g + Ca' lam = 0``, a row active at its
upper bound needs ``lam >= 0`` and one at its lower bound ``lam <= 0`` (equality rows are
free).  When the signs hold, ``y`` satisfies the KKT conditions of the convex QP and is a
global optimum; when they do not (a wrong active set, or non-unique multipliers at a
degenerate point) the answer is only "no worse", and the caller may iterate.
"""

from __future__ import annotations

import numpy as np

from .qp import INACTIVE, LOWER, QP, UPPER


def polish(qp: QP, y: np.ndarray, active_tol: float = 1e-7, feas_tol: float = 1e-9) -> tuple[np.ndarray | None, bool]:
    """``(yp, certified)``: the face optimum of ``qp`` at the active set of ``y`` (``None``
    if it is not feasible within ``feas_tol * (1 + scale)`` or worse than ``y``), and
    whether its multipliers certify it optimal."""
    rows, bnds = qp.activation(y, active_tol)
    n = qp.n
    r_on, b_on = rows != INACTIVE, bnds != INACTIVE
    Ca = np.vstack([qp.C[r_on], np.eye(n)[b_on]])
    ba = np.concatenate([
        np.where(rows[r_on] == LOWER, qp.l[r_on], qp.u[r_on]),
        np.where(bnds[b_on] == LOWER, qp.lb[b_on], qp.ub[b_on]),
    ])
    # an EQUALITY row has l == u, so taking u for it is right
    k = Ca.shape[0]
    K = np.zeros((n + k, n + k))
    K[:n, :n] = qp.H
    K[:n, n:] = Ca.T
    K[n:, :n] = Ca
    rhs = np.concatenate([-qp.g, ba])
    scale = 1.0 + max(np.max(np.abs(ba), initial=0.0), np.max(np.abs(y), initial=0.0))
    f = qp.objective(y)
    kinds = np.concatenate([rows[r_on], bnds[b_on]])
    for sol in _kkt_solutions(K, rhs):
        yp, lam = sol[:n], sol[n:]
        if qp.infeasibility(yp) <= feas_tol * scale and qp.objective(yp) <= f + 1e-9 * (1.0 + abs(f)):
            dual_tol = 1e-9 * (1.0 + np.max(np.abs(lam), initial=0.0))
            wrong = ((kinds == UPPER) & (lam < -dual_tol)) | ((kinds == LOWER) & (lam > dual_tol))
            return yp, not wrong.any()
    return None, False


def _kkt_solutions(K: np.ndarray, rhs: np.ndarray):
    """Candidate solutions of the (possibly singular but consistent) system ``K s = rhs``:
    LU first (cheap, right when ``K`` is regular), then the minimum-norm least-squares
    solution (right when it is singular; LU then gives garbage of small residual)."""
    try:
        sol = np.linalg.solve(K, rhs)
        if np.all(np.isfinite(sol)):
            yield sol
    except np.linalg.LinAlgError:
        pass
    yield np.linalg.lstsq(K, rhs, rcond=None)[0]
