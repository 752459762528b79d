"""Clarabel (interior point, Apache-2.0) through cvxpy: the reference backend.  Slow (cvxpy
canonicalises every call, ~ms) but independent of the active-set codes; its answer is
polished by the cascade."""

from __future__ import annotations

import time

import cvxpy as cp
import numpy as np

from ...core.hierarchy import Status
from ..qp import QP, QPResult
from .base import Backend

_STATUS = {
    cp.OPTIMAL: Status.OPTIMAL,
    cp.OPTIMAL_INACCURATE: Status.OPTIMAL,
    cp.INFEASIBLE: Status.INFEASIBLE,
    cp.INFEASIBLE_INACCURATE: Status.INFEASIBLE,
    cp.USER_LIMIT: Status.MAX_ITERATIONS,
}


class ClarabelBackend(Backend):
    name = "clarabel"
    supports_time_limit = True

    def __init__(self, eps: float = 1e-10) -> None:
        self.eps = eps

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        y = cp.Variable(qp.n)
        H = 0.5 * (qp.H + qp.H.T)
        objective = 0.5 * cp.quad_form(y, cp.psd_wrap(H)) + qp.g @ y
        cons = []
        eq = qp.l == qp.u
        if eq.any():
            cons.append(qp.C[eq] @ y == qp.l[eq])
        for M, lo, hi in ((qp.C[~eq], qp.l[~eq], qp.u[~eq]), (np.eye(qp.n), qp.lb, qp.ub)):
            fl, fu = np.isfinite(lo), np.isfinite(hi)
            if fl.any():
                cons.append(M[fl] @ y >= lo[fl])
            if fu.any():
                cons.append(M[fu] @ y <= hi[fu])
        prob = cp.Problem(cp.Minimize(objective), cons)
        opts = dict(tol_gap_abs=self.eps, tol_gap_rel=self.eps, tol_feas=self.eps, tol_ktratio=1e-8,
                    max_iter=int(max_iter) if max_iter else 200)
        if time_limit:
            opts["time_limit"] = float(time_limit)
        t0 = time.perf_counter()
        try:
            prob.solve(solver=cp.CLARABEL, **opts)
        except cp.SolverError as exc:
            return QPResult(None, Status.FAILED, 0, time.perf_counter() - t0, f"clarabel: {exc}")
        dt = time.perf_counter() - t0
        status = _STATUS.get(prob.status, Status.FAILED)
        if status == Status.MAX_ITERATIONS and time_limit and dt >= time_limit:
            status = Status.TIME_LIMIT
        iters = int(prob.solver_stats.num_iters or 0)
        x = np.array(y.value) if status == Status.OPTIMAL and y.value is not None else None
        if status == Status.OPTIMAL and x is None:
            status = Status.FAILED
        return QPResult(x, status, iters, dt, "" if x is not None else f"clarabel {prob.status}")
