"""PIQP (proximal interior point, BSD-2) through its native dense solver: two-sided rows,
simple bounds, a PSD Hessian is fine; one workspace per slot, updated in place.  An interior
point method has no warm start; its answer is polished by the cascade."""

from __future__ import annotations

import time

import numpy as np
import piqp

from ...core.hierarchy import Status
from ..qp import QP, QPResult
from ..tolerances import DEFAULT_TOLERANCES
from .base import Backend

_STATUS = {
    piqp.PIQP_SOLVED: Status.OPTIMAL,
    piqp.PIQP_MAX_ITER_REACHED: Status.MAX_ITERATIONS,
    piqp.PIQP_PRIMAL_INFEASIBLE: Status.INFEASIBLE,
}
_WORDS = {
    piqp.PIQP_SOLVED: "solved", piqp.PIQP_MAX_ITER_REACHED: "iteration limit reached",
    piqp.PIQP_PRIMAL_INFEASIBLE: "primal infeasible", piqp.PIQP_DUAL_INFEASIBLE: "dual infeasible",
    piqp.PIQP_NUMERICS: "numerical problems", piqp.PIQP_UNSOLVED: "unsolved",
    piqp.PIQP_INVALID_SETTINGS: "invalid settings",
}


class PiqpBackend(Backend):
    name = "piqp"

    def __init__(self, tolerances=DEFAULT_TOLERANCES, eps: float = 1e-9) -> None:
        super().__init__(tolerances)
        self.eps = eps
        self._solvers: dict[int, tuple[piqp.DenseSolver, tuple]] = {}

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        eq = qp.l == qp.u
        A, b = np.asfortranarray(qp.C[eq]), qp.l[eq]
        G = np.asfortranarray(qp.C[~eq])
        data = dict(P=np.asfortranarray(qp.H), c=qp.g, A=A, b=b, G=G, h_l=qp.l[~eq], h_u=qp.u[~eq], x_l=qp.lb, x_u=qp.ub)  # piqp takes inf, not big numbers
        key = (qp.n, A.shape[0], G.shape[0])
        t0 = time.perf_counter()
        iterations = 0
        # An interior point code may stall at a tight tolerance on the flat (singular-Hessian)
        # level QPs of a hierarchy, or call one of them dual infeasible (they are bounded
        # below: sums of squares).  The cascade polishes the answer exactly, so a looser
        # tolerance is retried before giving up (not when the caller set an iteration limit).
        for eps in (self.eps, 10 * self.eps, 100 * self.eps) if not max_iter else (self.eps,):
            solver = self._solver(slot, key, data, eps)
            solver.settings.max_iter = int(max_iter) if max_iter else 500
            status = solver.solve()
            iterations += int(solver.result.info.iter)
            if status == piqp.PIQP_SOLVED:
                break
            self._solvers.pop(slot, None)
        dt = time.perf_counter() - t0
        mapped = _STATUS.get(status, Status.FAILED)
        if mapped != Status.OPTIMAL:
            return QPResult(None, mapped, iterations, dt, f"piqp: {_WORDS.get(status, str(status))} ({status.name})")
        res = solver.result
        z_lo, z_hi = np.zeros(qp.m + qp.n), np.zeros(qp.m + qp.n)
        z_lo[:qp.m][~eq], z_hi[:qp.m][~eq] = res.z_l, res.z_u
        z_lo[qp.m:], z_hi[qp.m:] = res.z_bl, res.z_bu
        return QPResult(np.array(res.x), mapped, iterations, dt, duals=(z_lo, z_hi))

    def _solver(self, slot: int, key: tuple, data: dict, eps: float) -> piqp.DenseSolver:
        """The slot's workspace, updated in place when the sizes and tolerance match."""
        cached = self._solvers.get(slot)
        if cached is not None and cached[1] == (key, eps):
            cached[0].update(**data)
            return cached[0]
        solver = piqp.DenseSolver()
        s = solver.settings
        s.eps_abs, s.eps_rel, s.eps_duality_gap_abs, s.eps_duality_gap_rel = eps, 0.0, eps, 0.0
        solver.setup(**data)
        self._solvers[slot] = (solver, (key, eps))
        return solver
