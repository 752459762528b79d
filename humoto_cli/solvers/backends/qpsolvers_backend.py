"""Any QP solver the qpsolvers library knows (``backend: qpsolvers:NAME``: osqp, highs,
clarabel, proxqp, piqp, daqp, quadprog, scs, gurobi, mosek, … as installed).

qpsolvers takes ``min 1/2 y'Py + q'y, G y <= h, A y = b, lb <= y <= ub``: equality rows go
to ``A``, the finite upper sides ``C y <= u`` and lower sides ``-C y <= -l`` to ``G``, the
bounds to ``lb, ub`` (infinite entries are no bound for every solver qpsolvers wraps).
``options`` are passed to the solver as they are.  qpsolvers reports only whether a solution
was found; the solver's own status (where qpsolvers keeps it) is translated into a status
and given in words."""

from __future__ import annotations

import time
import warnings

import numpy as np
import qpsolvers

from ...core.hierarchy import Status
from ..qp import QP, QPResult
from ..tolerances import DEFAULT_TOLERANCES
from .base import Backend, stdout_silenced

#: the names the solvers give to an iteration and a time limit
_ITERATION_OPTION = {"osqp": "max_iter", "clarabel": "max_iter", "proxqp": "max_iter", "piqp": "max_iter",
                     "scs": "max_iters", "daqp": "iter_limit", "highs": "qp_iteration_limit"}
_TIME_OPTION = {"osqp": "time_limit", "clarabel": "time_limit", "highs": "time_limit", "scs": "time_limit_secs"}
#: solvers that need a positive definite Hessian (hmt regularises singular levels for them)
_NEEDS_PD = {"quadprog", "daqp"}
#: default options (the caller's options win): HiGHS quiet, and its QP active-set method
#: capped (it can cycle for ever on degenerate level QPs; measured on a random hierarchy,
#: where the capped call fails in 0.7 s and the regularised retry solves it)
_DEFAULT_OPTIONS = {"highs": {"output_flag": False, "qp_iteration_limit": 10000}}


def library_status(solution) -> str:
    """The solver's own status as qpsolvers keeps it in ``extras`` (``""`` when it does not)."""
    extras = solution.extras or {}
    status = extras.get("status")
    if status is None and "info" in extras:
        info = extras["info"]
        status = info.get("status") if isinstance(info, dict) else getattr(info, "status", None)
    if status is None:
        return ""
    return str(getattr(status, "name", status))


def translate(words: str) -> Status:
    """A failed solve's status from the solver's words."""
    w = words.lower()
    if "time" in w:
        return Status.TIME_LIMIT
    if "iter" in w:
        return Status.MAX_ITERATIONS
    if "infeasible" in w and "dual" not in w:
        return Status.INFEASIBLE
    return Status.FAILED


def _iterations(solution) -> int:
    extras = solution.extras or {}
    info = extras.get("info", extras)
    for key in ("iter", "iterations"):
        value = info.get(key) if isinstance(info, dict) else getattr(info, key, None)
        if value is not None:
            return int(np.ravel(value)[0])  # quadprog: (iterations, constraints dropped)
    return 0


class QpsolversBackend(Backend):
    def __init__(self, tolerances=DEFAULT_TOLERANCES, solver: str = "", options: dict | None = None) -> None:
        super().__init__(tolerances)
        if solver not in qpsolvers.available_solvers:
            raise ImportError(f"qpsolvers has no installed solver {solver!r} "
                              f"(installed: {', '.join(sorted(qpsolvers.available_solvers))})")
        self.solver, self.options = solver, {**_DEFAULT_OPTIONS.get(solver, {}), **(options or {})}
        self.name = f"qpsolvers:{solver}"
        self.needs_pd = solver in _NEEDS_PD
        self.supports_time_limit = solver in _TIME_OPTION
    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        eq = qp.l == qp.u
        fu, fl = np.flatnonzero(~eq & np.isfinite(qp.u)), np.flatnonzero(~eq & np.isfinite(qp.l))
        G = np.vstack([qp.C[fu], -qp.C[fl]])
        h = np.concatenate([qp.u[fu], -qp.l[fl]])
        problem = qpsolvers.Problem(qp.H, qp.g, G if G.shape[0] else None, h if G.shape[0] else None,
                                    qp.C[eq] if eq.any() else None, qp.l[eq] if eq.any() else None,
                                    qp.lb, qp.ub)
        options = dict(self.options)
        if max_iter and self.solver in _ITERATION_OPTION:
            options[_ITERATION_OPTION[self.solver]] = int(max_iter)
        if time_limit and self.supports_time_limit:
            options[_TIME_OPTION[self.solver]] = float(time_limit)
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings(), stdout_silenced():  # qpsolvers warns on conversions and
                warnings.simplefilter("ignore")  # failures (reported here); some solvers print
                solution = qpsolvers.solve_problem(problem, solver=self.solver, **options)
        except Exception as exc:  # noqa: BLE001  (a solver library's own exception types vary)
            return QPResult(None, Status.FAILED, 0, time.perf_counter() - t0, f"{self.name}: {exc}")
        dt = time.perf_counter() - t0
        iterations = _iterations(solution)
        if not solution.found or solution.x is None:
            words = library_status(solution)
            status = translate(words) if words else Status.FAILED
            return QPResult(None, status, iterations, dt,
                            f"{self.name}: {words or 'no solution found (the library reports no status)'}")
        m = qp.m
        duals = (np.zeros(m + qp.n), np.zeros(m + qp.n))
        if solution.z is not None and solution.z.size == fu.size + fl.size:
            z = np.maximum(solution.z, 0.0)
            duals[1][fu], duals[0][fl] = z[:fu.size], z[fu.size:]
        if solution.z_box is not None and solution.z_box.size == qp.n:
            duals[1][m:], duals[0][m:] = np.maximum(solution.z_box, 0.0), np.maximum(-solution.z_box, 0.0)
        return QPResult(np.array(solution.x, dtype=float), Status.OPTIMAL, iterations, dt, duals=duals)
