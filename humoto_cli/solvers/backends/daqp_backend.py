"""DAQP (dual active-set, MIT) through its native ``daqp.Model``: two-sided rows, simple
bounds, warm start of the working set, one workspace per slot updated in place."""

from __future__ import annotations

import time
from ctypes import c_int

import daqp
import numpy as np

from ...core.hierarchy import Status
from ..qp import LOWER, QP, QPResult, UPPER
from ..tolerances import DEFAULT_TOLERANCES
from .base import Backend, finite

# DAQP constraint-sense bits and exit flags (daqp/include/constants.h; -7 measured with
# settings time_limit)
_ACTIVE, _LOWER, _IMMUTABLE = 1, 2, 4
_EXITFLAGS = {-1: Status.INFEASIBLE, -4: Status.MAX_ITERATIONS, -7: Status.TIME_LIMIT}
_WORDS = {
    2: "soft optimal", 1: "optimal", -1: "infeasible", -2: "cycling detected", -3: "unbounded",
    -4: "iteration limit reached", -5: "non-convex (the Hessian is not positive definite)",
    -6: "overdetermined initial working set", -7: "time limit reached",
}
_DAQP_INF = 1e30


def exitflag_words(flag: int) -> str:
    """DAQP's exit flag in words, with the flag: ``iteration limit reached (exitflag -4)``."""
    return f"{_WORDS.get(flag, 'unknown exit')} (exitflag {flag})"


class DaqpBackend(Backend):
    name = "daqp"
    exact = True
    needs_pd = True
    supports_time_limit = True

    def __init__(self, tolerances=DEFAULT_TOLERANCES) -> None:
        super().__init__(tolerances)
        self._models: dict[int, tuple[daqp.Model, tuple[int, int], np.ndarray]] = {}

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        n, m = qp.n, qp.m
        if m == 0:  # daqp 0.11 cannot update an empty A in place: keep one void row 0 y in R
            qp = QP(qp.H, qp.g, np.zeros((1, n)), np.array([-np.inf]), np.array([np.inf]), qp.lb, qp.ub)
            active = None if active is None else (np.zeros(1, dtype=np.int8), active[1])
            m = 1
        bu = finite(np.concatenate([qp.ub, qp.u]), _DAQP_INF)
        bl = finite(np.concatenate([qp.lb, qp.l]), _DAQP_INF)
        eq = bl == bu
        sense = np.zeros(n + m, dtype=c_int)
        sense[eq] = _ACTIVE | _IMMUTABLE
        if active is not None:
            codes = np.concatenate([active[1], active[0]])
            sense[(codes == LOWER) & ~eq] = _ACTIVE | _LOWER
            sense[(codes == UPPER) & ~eq] = _ACTIVE
        C = np.ascontiguousarray(qp.C)
        # eps_prox = 0: no automatic proximal iterations.  They bias an ill-conditioned but
        # regular H (a 1e-6 weight beside a 1e6 one); hmt regularises singular levels itself.
        settings = {"iter_limit": int(max_iter) if max_iter else 10000, "time_limit": float(time_limit or 0.0),
                    "eps_prox": 0.0}
        t0 = time.perf_counter()
        cached = self._models.get(slot)
        if cached is not None and cached[1] == (n, m):
            model = cached[0]
            model.settings = settings
            same_eq = np.array_equal(cached[2], eq)
            flag = model.update(H=qp.H, f=qp.g, A=C, bupper=bu, blower=bl,
                                sense=None if (same_eq and active is None) else sense)
        else:
            model = daqp.Model()
            model.settings = settings
            kw = {"primal_start": np.asarray(y0, dtype=float)} if (y0 is not None and active is None) else {}
            flag, _ = model.setup(qp.H, qp.g, C, bu, bl, sense, **kw)
        if flag < 0:
            self._models.pop(slot, None)
            return QPResult(None, Status.FAILED, 0, time.perf_counter() - t0, f"daqp setup failed: {exitflag_words(flag)}")
        self._models[slot] = (model, (n, m), eq)
        x, _, exitflag, info = model.solve()
        dt = time.perf_counter() - t0
        if exitflag > 0:
            return QPResult(np.array(x), Status.OPTIMAL, int(info["iterations"]), dt)
        self._models.pop(slot, None)  # do not warm start from a failed working set
        status = _EXITFLAGS.get(exitflag, Status.FAILED)
        return QPResult(None, status, int(info["iterations"]), dt, f"daqp: {exitflag_words(exitflag)}")
