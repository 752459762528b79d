"""quadprog (Goldfarb-Idnani dual active set).  GPL-2.0-or-later, so it is an optional
extra (``pip install "humoto-cli[quadprog]"``), never a dependency of hmt itself (Apache-2.0).

quadprog takes only ``C' y >= b`` rows with the equalities first: two-sided rows and bounds
are split here, and there is no warm start, iteration or time limit."""

from __future__ import annotations

import time

import numpy as np

from ...core.hierarchy import Status
from ..qp import QP, QPResult
from ..tolerances import DEFAULT_TOLERANCES
from .base import Backend


class QuadprogBackend(Backend):
    name = "quadprog"
    exact = True
    needs_pd = True

    def __init__(self, tolerances=DEFAULT_TOLERANCES) -> None:
        super().__init__(tolerances)
        import quadprog  # noqa: F401  (fails early with ImportError when the extra is missing)

        self._solve_qp = quadprog.solve_qp

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        n = qp.n
        eye = np.eye(n)
        eq = qp.l == qp.u
        blocks = [(qp.C[eq], qp.l[eq])]
        bound_eq = qp.lb == qp.ub
        blocks.append((eye[bound_eq], qp.lb[bound_eq]))
        meq = int(eq.sum() + bound_eq.sum())
        for M, lo, hi in ((qp.C[~eq], qp.l[~eq], qp.u[~eq]), (eye[~bound_eq], qp.lb[~bound_eq], qp.ub[~bound_eq])):
            fl, fu = np.isfinite(lo), np.isfinite(hi)
            blocks.append((M[fl], lo[fl]))
            blocks.append((-M[fu], -hi[fu]))
        Ct = np.vstack([b[0] for b in blocks]).T
        b = np.concatenate([b[1] for b in blocks])
        if Ct.shape[1] == 0:  # quadprog needs at least one row: add the void 0 >= -1
            Ct, b = np.zeros((n, 1)), np.array([-1.0])
        t0 = time.perf_counter()
        try:
            x, _, _, iters, _, _ = self._solve_qp(qp.H, -qp.g, Ct, b, meq)
        except ValueError as exc:
            dt = time.perf_counter() - t0
            status = Status.INFEASIBLE if "inconsistent" in str(exc) else Status.FAILED
            return QPResult(None, status, 0, dt, f"quadprog: {exc}")
        return QPResult(np.asarray(x), Status.OPTIMAL, int(iters[0]), time.perf_counter() - t0)
