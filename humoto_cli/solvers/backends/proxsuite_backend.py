"""ProxQP (proxsuite, augmented Lagrangian, BSD-2) through its native dense API with box
constraints: two-sided rows, simple bounds, PSD Hessian; one workspace per slot, updated in
place.  Its answer is polished by the cascade.

ProxQP reports some feasible problems as primal infeasible, after ``update`` (measured,
../shared/reference/solvers.md 3b) and on inequality-only hierarchy levels even fresh.  Such a
report is checked: the problem is solved again in a fresh workspace and then in ProxQP's
closest-feasible mode, whose answer is accepted only if it (nearly) satisfies every row and
bound; the cascade's polishing then puts it on the constraints exactly.
(Tightening ``eps_primal_inf`` instead would stop it from detecting real infeasibility.)"""

from __future__ import annotations

import time

import numpy as np
import proxsuite

from ...core.hierarchy import Status
from ..qp import QP, QPResult
from ..tolerances import DEFAULT_TOLERANCES
from .base import Backend, finite

_out = proxsuite.proxqp.QPSolverOutput
_STATUS = {
    _out.PROXQP_SOLVED: Status.OPTIMAL,
    _out.PROXQP_MAX_ITER_REACHED: Status.MAX_ITERATIONS,
    _out.PROXQP_PRIMAL_INFEASIBLE: Status.INFEASIBLE,
}
_WORDS = {
    _out.PROXQP_SOLVED: "solved", _out.PROXQP_MAX_ITER_REACHED: "iteration limit reached",
    _out.PROXQP_PRIMAL_INFEASIBLE: "primal infeasible", _out.PROXQP_DUAL_INFEASIBLE: "dual infeasible",
    _out.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE: "only a closest primal-feasible point, which violates the constraints",
    _out.PROXQP_NOT_RUN: "not run",
}


class ProxsuiteBackend(Backend):
    name = "proxsuite"

    def __init__(self, tolerances=DEFAULT_TOLERANCES, eps: float = 1e-9) -> None:
        super().__init__(tolerances)
        self.eps = eps
        self._solvers: dict[int, tuple[object, tuple]] = {}

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        eq = qp.l == qp.u
        n, n_eq, n_in = qp.n, int(eq.sum()), int((~eq).sum())
        data = (qp.H, qp.g, qp.C[eq], qp.l[eq], qp.C[~eq], finite(qp.l[~eq]), finite(qp.u[~eq]), finite(qp.lb), finite(qp.ub))
        key = (n, n_eq, n_in)
        t0 = time.perf_counter()
        cached = self._solvers.get(slot)
        updated = cached is not None and cached[1] == key
        if updated:
            solver = cached[0]
            solver.update(*data)
        else:
            solver = self._fresh(slot, key, data)
        solver.settings.max_iter = int(max_iter) if max_iter else 1000
        solver.solve()
        if updated and solver.results.info.status != _out.PROXQP_SOLVED and not max_iter:
            # ProxQP can fail on a feasible problem after update(); a fresh workspace does not
            solver = self._fresh(slot, key, data)
            solver.solve()
        if solver.results.info.status == _out.PROXQP_PRIMAL_INFEASIBLE and not max_iter:
            # ProxQP calls some feasible QPs infeasible (seen on inequality-only hierarchy
            # levels).  Its closest-feasible mode then returns the optimum itself, accepted
            # below when it (nearly) satisfies every row and bound.
            solver = self._fresh(slot, key, data, closest_feasible=True)
            solver.solve()
        dt = time.perf_counter() - t0
        res = solver.results
        mapped = _STATUS.get(res.info.status, Status.FAILED)
        if res.info.status == _out.PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE:
            scale = 1.0 + float(np.max(np.abs(res.x), initial=0.0))
            # nearly feasible is enough: the cascade polishes it onto the constraints exactly
            # (ProxQP's closest-feasible answers vary from run to run by ~1e-7)
            near = qp.infeasibility(np.array(res.x)) <= self.tolerances.closest_feasible * scale
            mapped = Status.OPTIMAL if near else Status.INFEASIBLE
        if mapped != Status.OPTIMAL:
            return QPResult(None, mapped, int(res.info.iter), dt, f"proxsuite: {_WORDS.get(res.info.status, str(res.info.status))} ({res.info.status.name})")
        # z: one multiplier per inequality row then per bound; > 0 upper side, < 0 lower side
        z = np.zeros(qp.m + qp.n)
        z[:qp.m][~eq] = res.z[:n_in]
        z[qp.m:] = res.z[n_in:]
        return QPResult(np.array(res.x), mapped, int(res.info.iter), dt, duals=(np.maximum(-z, 0), np.maximum(z, 0)))

    def _fresh(self, slot: int, key: tuple, data: tuple, closest_feasible: bool = False):
        solver = proxsuite.proxqp.dense.QP(*key, True)
        s = solver.settings
        s.eps_abs, s.eps_rel = self.eps, 0.0
        s.max_iter = 1000
        s.max_iter_in = 100  # max_iter bounds only the outer loop (default inner cap: 1500 each)
        s.primal_infeasibility_solving = closest_feasible
        if closest_feasible:  # on a truly infeasible QP this mode can grind for a long time
            s.max_iter = 200
        solver.init(*data)
        self._solvers[slot] = (solver, key)
        return solver
