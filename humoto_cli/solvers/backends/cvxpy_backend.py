"""Any QP solver cvxpy knows (``backend: cvxpy:SOLVER``, default ``CLARABEL``), through
cvxpy's modelling layer: ``min 1/2 y'Hy + g'y`` with the equality rows, the finite lower
sides and the finite upper sides of rows and bounds as three constraint blocks.

For prototyping and cross-checks: cvxpy canonicalises the problem on every call
(milliseconds).  ``options`` are passed to ``Problem.solve`` as they are (the solver's own
settings, e.g. ``eps_abs`` for OSQP).  Statuses are cvxpy's words; an ``optimal_inaccurate``
answer is polished and certified (or reported uncertified) like any other.
"""

from __future__ import annotations

import time
import warnings

import cvxpy as cp
import numpy as np

from ...core.hierarchy import Status
from ..qp import QP, QPResult
from ..tolerances import DEFAULT_TOLERANCES
from .base import Backend, stdout_silenced

_STATUS = {
    cp.OPTIMAL: Status.OPTIMAL,
    cp.OPTIMAL_INACCURATE: Status.OPTIMAL,
    cp.INFEASIBLE: Status.INFEASIBLE,
    cp.INFEASIBLE_INACCURATE: Status.INFEASIBLE,
}
#: the names cvxpy's solver interfaces give to an iteration and a time limit
_ITERATION_OPTION = {"CLARABEL": "max_iter", "OSQP": "max_iter", "PIQP": "max_iter", "PROXQP": "max_iter",
                     "SCS": "max_iters", "ECOS": "max_iters"}
_TIME_OPTION = {"CLARABEL": "time_limit", "OSQP": "time_limit", "SCS": "time_limit_secs"}


class CvxpyBackend(Backend):
    def __init__(self, tolerances=DEFAULT_TOLERANCES, solver: str = "CLARABEL", options: dict | None = None) -> None:
        super().__init__(tolerances)
        solver = solver.upper()
        if solver not in cp.installed_solvers():
            raise ImportError(f"cvxpy has no installed solver {solver!r} (installed: {', '.join(cp.installed_solvers())})")
        self.solver, self.options = solver, dict(options or {})
        self.name = f"cvxpy:{solver}"
        self.supports_time_limit = solver in _TIME_OPTION
    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        y = cp.Variable(qp.n)
        objective = 0.5 * cp.quad_form(y, cp.psd_wrap(0.5 * (qp.H + qp.H.T))) + qp.g @ y
        M = np.vstack([qp.C, np.eye(qp.n)])
        lo, hi = np.concatenate([qp.l, qp.lb]), np.concatenate([qp.u, qp.ub])
        eq = lo == hi
        cons, sides = [], []  # sides: (indices among rows + bounds, 0 lower | 1 upper, constraint)
        if eq.any():
            cons.append(M[eq] @ y == lo[eq])
        for side, idx in ((0, np.flatnonzero(~eq & np.isfinite(lo))), (1, np.flatnonzero(~eq & np.isfinite(hi)))):
            if idx.size:
                cons.append(M[idx] @ y >= lo[idx] if side == 0 else M[idx] @ y <= hi[idx])
                sides.append((idx, side, cons[-1]))
        options = dict(self.options)
        if max_iter and self.solver in _ITERATION_OPTION:
            options[_ITERATION_OPTION[self.solver]] = int(max_iter)
        if time_limit and self.supports_time_limit:
            options[_TIME_OPTION[self.solver]] = float(time_limit)
        prob = cp.Problem(cp.Minimize(objective), cons)
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings(), stdout_silenced():  # reported here, not printed
                warnings.simplefilter("ignore")
                prob.solve(solver=self.solver, **options)
        except cp.SolverError as exc:
            return QPResult(None, Status.FAILED, 0, time.perf_counter() - t0, f"{self.name}: solver error: {exc}")
        except (TypeError, ValueError) as exc:  # an option the solver does not take
            return QPResult(None, Status.FAILED, 0, time.perf_counter() - t0, f"{self.name}: {exc}")
        dt = time.perf_counter() - t0
        status = _STATUS.get(prob.status, Status.FAILED)
        if prob.status == cp.USER_LIMIT:
            status = Status.TIME_LIMIT if time_limit and dt >= time_limit else Status.MAX_ITERATIONS
        iterations = int(prob.solver_stats.num_iters or 0) if prob.solver_stats else 0
        if status != Status.OPTIMAL or y.value is None:
            words = str(prob.status).replace("_", " ")
            return QPResult(None, Status.FAILED if status == Status.OPTIMAL else status, iterations, dt, f"{self.name}: {words}")
        duals = (np.zeros(M.shape[0]), np.zeros(M.shape[0]))
        for idx, side, con in sides:
            if con.dual_value is not None:
                duals[side][idx] = np.maximum(np.asarray(con.dual_value, dtype=float), 0.0)
        return QPResult(np.array(y.value), status, iterations, dt, duals=duals)
