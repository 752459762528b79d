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

    def __init__(self, eps: float = 1e-12) -> None:
        self.eps = eps

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        y = cp.Variable(qp.n)
        H = 0.5 * (qp.H + qp.H.T)
        objective = 0.5 * cp.quad_form(y, cp.psd_wrap(H)) + qp.g @ y
        cons, sides = [], []  # sides: (index of each constraint row among rows + bounds, 0 lower | 1 upper)
        eq = qp.l == qp.u
        if eq.any():
            cons.append(qp.C[eq] @ y == qp.l[eq])
        all_lo, all_hi = np.concatenate([np.where(eq, -np.inf, qp.l), qp.lb]), np.concatenate([np.where(eq, np.inf, qp.u), qp.ub])
        M = np.vstack([qp.C, np.eye(qp.n)])
        fl, fu = np.flatnonzero(np.isfinite(all_lo)), np.flatnonzero(np.isfinite(all_hi))
        if fl.size:
            cons.append(M[fl] @ y >= all_lo[fl])
            sides.append((fl, 0, len(cons) - 1))
        if fu.size:
            cons.append(M[fu] @ y <= all_hi[fu])
            sides.append((fu, 1, len(cons) - 1))
        prob = cp.Problem(cp.Minimize(objective), cons)
        t0 = time.perf_counter()
        # a relative duality gap of eps leaves eps*|f| on the table, which a lower level of a
        # hierarchy can turn into a large difference: ask for a tight gap, loosen on failure
        for eps in (self.eps, 100 * self.eps, 1e4 * self.eps):
            opts = dict(tol_gap_abs=eps, tol_gap_rel=eps, tol_feas=max(eps, 1e-10), tol_ktratio=1e-8,
                        max_iter=int(max_iter) if max_iter else 200)
            if time_limit:
                opts["time_limit"] = float(time_limit)
            try:
                prob.solve(solver=cp.CLARABEL, **opts)
            except cp.SolverError as exc:
                message = f"clarabel: {exc}"
                continue
            if prob.status == cp.OPTIMAL or max_iter or time_limit:
                break
        else:
            if prob.status is None:
                return QPResult(None, Status.FAILED, 0, time.perf_counter() - t0, message)
        dt = time.perf_counter() - t0
        status = _STATUS.get(prob.status, Status.FAILED)
        if status == Status.MAX_ITERATIONS and time_limit and dt >= time_limit:
            status = Status.TIME_LIMIT
        iters = int(prob.solver_stats.num_iters or 0)
        if status != Status.OPTIMAL or y.value is None:
            return QPResult(None, Status.FAILED if status == Status.OPTIMAL else status, iters, dt, f"clarabel {prob.status}")
        duals = (np.zeros(M.shape[0]), np.zeros(M.shape[0]))
        for idx, side, k in sides:
            duals[side][idx] = np.maximum(np.asarray(cons[k].dual_value, dtype=float), 0.0)
        return QPResult(np.array(y.value), status, iters, dt, duals=duals)
