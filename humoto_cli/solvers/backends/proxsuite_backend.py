"""ProxQP (proxsuite, augmented Lagrangian, BSD-2) through its native dense API with box
constraints: two-sided rows, simple bounds, PSD Hessian; one workspace per slot, updated in
place.  Its answer is polished by the cascade.

The infeasibility thresholds are tightened (1e-12): with the defaults ProxQP reports feasible
problems as primal infeasible after ``update`` (measured, ../shared/reference/solvers.md 3b)."""

from __future__ import annotations

import time

import numpy as np
import proxsuite

from ...core.hierarchy import Status
from ..qp import QP, QPResult
from .base import Backend, finite

_out = proxsuite.proxqp.QPSolverOutput
_STATUS = {
    _out.PROXQP_SOLVED: Status.OPTIMAL,
    _out.PROXQP_MAX_ITER_REACHED: Status.MAX_ITERATIONS,
    _out.PROXQP_PRIMAL_INFEASIBLE: Status.INFEASIBLE,
}


class ProxsuiteBackend(Backend):
    name = "proxsuite"

    def __init__(self, eps: float = 1e-9) -> None:
        self.eps = eps
        self._solvers: dict[int, tuple[object, tuple]] = {}

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        eq = qp.l == qp.u
        n, n_eq, n_in = qp.n, int(eq.sum()), int((~eq).sum())
        data = (qp.H, qp.g, qp.C[eq], qp.l[eq], qp.C[~eq], finite(qp.l[~eq]), finite(qp.u[~eq]), finite(qp.lb), finite(qp.ub))
        key = (n, n_eq, n_in)
        t0 = time.perf_counter()
        cached = self._solvers.get(slot)
        if cached is not None and cached[1] == key:
            solver = cached[0]
            solver.update(*data)
        else:
            solver = proxsuite.proxqp.dense.QP(n, n_eq, n_in, True)
            s = solver.settings
            s.eps_abs, s.eps_rel = self.eps, 0.0
            s.eps_primal_inf = s.eps_dual_inf = 1e-12
            solver.init(*data)
            self._solvers[slot] = (solver, key)
        solver.settings.max_iter = int(max_iter) if max_iter else 10000
        solver.solve()
        dt = time.perf_counter() - t0
        res = solver.results
        mapped = _STATUS.get(res.info.status, Status.FAILED)
        x = np.array(res.x) if mapped == Status.OPTIMAL else None
        return QPResult(x, mapped, int(res.info.iter), dt, "" if x is not None else f"proxsuite {res.info.status}")
