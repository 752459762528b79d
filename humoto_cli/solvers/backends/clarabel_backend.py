"""Clarabel (interior point, Apache-2.0) through its own Python API: the reference backend.

The QP ``min 1/2 y'Hy + g'y, l <= C y <= u, lb <= y <= ub`` becomes Clarabel's conic form
``min 1/2 y'Py + q'y, A y + s = b, s in K``: equality rows (and fixed bounds) in the zero
cone, every finite upper side ``M y <= u`` and lower side ``-M y <= -l`` in the non-negative
cone (rows and bounds stacked as ``M = [C; I]``), ``P`` the upper triangle of ``H`` in CSC
form.  The multipliers of those cone rows are the duals of the sides, which guide the
polish.  Independent of the active-set codes; its answer is polished by the cascade.
"""

from __future__ import annotations

import time

import clarabel
import numpy as np
from scipy import sparse

from ...core.hierarchy import Status
from ..qp import QP, QPResult
from ..tolerances import DEFAULT_TOLERANCES
from .base import Backend

_S = clarabel.SolverStatus
_STATUS = {
    _S.Solved: Status.OPTIMAL,
    _S.AlmostSolved: Status.OPTIMAL,  # accepted only after the tolerance ladder (see solve)
    _S.PrimalInfeasible: Status.INFEASIBLE,
    _S.AlmostPrimalInfeasible: Status.INFEASIBLE,
    _S.MaxIterations: Status.MAX_ITERATIONS,
    _S.MaxTime: Status.TIME_LIMIT,
}
_WORDS = {
    _S.Solved: "solved", _S.AlmostSolved: "solved to reduced accuracy", _S.PrimalInfeasible: "primal infeasible",
    _S.AlmostPrimalInfeasible: "primal infeasible to reduced accuracy", _S.DualInfeasible: "dual infeasible",
    _S.AlmostDualInfeasible: "dual infeasible to reduced accuracy", _S.MaxIterations: "iteration limit reached",
    _S.MaxTime: "time limit reached", _S.NumericalError: "numerical error",
    _S.InsufficientProgress: "insufficient progress", _S.Unsolved: "unsolved",
}


def conic_form(qp: QP):
    """``(P, q, A, b, cones, sides, n_eq)`` of ``qp``: the zero-cone rows come first
    (``n_eq`` of them); ``sides`` gives, per non-negative cone row, its index among the rows
    then the bounds of ``qp`` and 1 for an upper side, 0 for a lower one."""
    M = np.vstack([qp.C, np.eye(qp.n)])
    lo, hi = np.concatenate([qp.l, qp.lb]), np.concatenate([qp.u, qp.ub])
    eq = lo == hi
    fu, fl = np.flatnonzero(~eq & np.isfinite(hi)), np.flatnonzero(~eq & np.isfinite(lo))
    A = np.vstack([M[eq], M[fu], -M[fl]])
    b = np.concatenate([lo[eq], hi[fu], -lo[fl]])
    n_eq, n_ineq = int(eq.sum()), fu.size + fl.size
    cones = ([clarabel.ZeroConeT(n_eq)] if n_eq else []) + ([clarabel.NonnegativeConeT(n_ineq)] if n_ineq else [])
    sides = (np.concatenate([fu, fl]), np.concatenate([np.ones(fu.size, dtype=int), np.zeros(fl.size, dtype=int)]))
    P = sparse.triu(sparse.csc_matrix(0.5 * (qp.H + qp.H.T)), format="csc")
    return P, qp.g, sparse.csc_matrix(A), b, cones, sides, n_eq


class ClarabelBackend(Backend):
    name = "clarabel"
    supports_time_limit = True

    def __init__(self, tolerances=DEFAULT_TOLERANCES, eps: float = 1e-12) -> None:
        super().__init__(tolerances)
        self.eps = eps

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        t0 = time.perf_counter()
        P, q, A, b, cones, (rows, upper), n_eq = conic_form(qp)
        iterations = 0
        # a relative duality gap of eps leaves eps*|f| on the table, which a lower level of a
        # hierarchy can turn into a large difference: ask for a tight gap, loosen while it
        # does not reach "solved" (not when the caller set a limit)
        for eps in (self.eps, 100 * self.eps, 1e4 * self.eps):
            settings = clarabel.DefaultSettings()
            settings.verbose = False
            settings.tol_gap_abs = settings.tol_gap_rel = eps
            settings.tol_feas = max(eps, 1e-10)
            settings.tol_ktratio = 1e-8
            settings.max_iter = int(max_iter) if max_iter else 200
            if time_limit:
                settings.time_limit = max(float(time_limit) - (time.perf_counter() - t0), 0.0)
            result = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
            iterations += int(result.iterations)
            if result.status == _S.Solved or max_iter or time_limit:
                break
        dt = time.perf_counter() - t0
        status = _STATUS.get(result.status, Status.FAILED)
        if status != Status.OPTIMAL:
            return QPResult(None, status, iterations, dt, f"clarabel: {_WORDS.get(result.status, str(result.status))}")
        z = np.maximum(np.asarray(result.z)[n_eq:], 0.0)
        duals = (np.zeros(qp.m + qp.n), np.zeros(qp.m + qp.n))
        duals[1][rows[upper == 1]] = z[upper == 1]
        duals[0][rows[upper == 0]] = z[upper == 0]
        return QPResult(np.array(result.x), status, iterations, dt, duals=duals)
