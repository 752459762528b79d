"""DAQP (dual active-set, MIT) through its native ``daqp.Model``: two-sided rows, simple
bounds, warm start of the working set, one workspace per slot updated in place."""

from __future__ import annotations

import time
import weakref
from collections import OrderedDict
from functools import lru_cache
import daqp
import numpy as np

from ...core.hierarchy import Status
from ..qp import LOWER, QP, QPResult, UPPER
from ..tolerances import DEFAULT_TOLERANCES
from .base import Backend, Bits, fingerprint

# DAQP constraint-sense bits and exit flags (daqp/include/constants.h; -7 measured with
# settings time_limit)
_ACTIVE, _LOWER, _IMMUTABLE = 1, 2, 4
_EXITFLAGS = {-1: Status.INFEASIBLE, -4: Status.MAX_ITERATIONS, -7: Status.TIME_LIMIT}
_LIMITS = (-4, -7)  # the exit flags of the iteration and the time limit
_WORDS = {
    2: "soft optimal", 1: "optimal", -1: "infeasible", -2: "cycling detected", -3: "unbounded",
    -4: "iteration limit reached", -5: "non-convex (the Hessian is not positive definite)",
    -6: "overdetermined initial working set", -7: "time limit reached",
}
_DAQP_INF = 1e30
_ITERATION_LIMIT = 10000  # DAQP's iteration limit when the caller sets none
_NO_LIMITS = (_ITERATION_LIMIT, 0.0)  # (iteration limit, time limit: none) of a call that sets neither
_SENSE = np.intc  # DAQP's sense array: C ints (numpy's own type: converting ctypes.c_int costs more than the array)
#: the sense of a guessed activation code (LOWER, INACTIVE, UPPER, EQUALITY at index code + 1):
#: active at the lower or the upper side; an equality code on a row whose sides differ is
#: inactive, and rows whose sides are equal are made active and immutable whatever their code
_SENSE_OF_CODE = np.zeros(4, dtype=_SENSE)
_SENSE_OF_CODE[LOWER + 1], _SENSE_OF_CODE[UPPER + 1] = _ACTIVE | _LOWER, _ACTIVE
_VOID_LOW, _VOID_HIGH = np.array([-np.inf]), np.array([np.inf])
_VOID_CODE = np.zeros(1, dtype=np.int8)


@lru_cache(maxsize=64)
def _void_row(n: int) -> tuple[np.ndarray, Bits]:
    """The void row of an empty A of ``n`` columns (never written) and its Bits, which a
    workspace holding it keeps as its A: recognised by identity (one pair per size)."""
    C = np.zeros((1, n))
    return C, Bits(C)


def exitflag_words(flag: int) -> str:
    """DAQP's exit flag in words, with the flag: ``iteration limit reached (exitflag -4)``."""
    return f"{_WORDS.get(flag, 'unknown exit')} (exitflag {flag})"


class _Workspace:
    """A ``daqp.Model`` and what was last written into it (``H`` and ``A`` as :class:`Bits`,
    so that an update passes only what changed: an unchanged ``A`` is not transformed again;
    ``eq`` the bytes of the mask of the rows and bounds of equal sides)."""

    __slots__ = ("model", "shape", "eq", "H", "A", "settings", "__weakref__")

    def __init__(self, model, shape, eq, H, A, settings) -> None:
        self.model, self.shape, self.eq, self.H, self.A, self.settings = model, shape, eq, H, A, settings


#: Workspaces kept per slot, one per distinct Hessian (least recently used dropped first): a
#: receding-horizon loop cycles through few Hessians (the walk: 20 in 74 steps, one per
#: phase of the gait), and a workspace whose H repeats skips the factorisation.
HESSIANS_PER_SLOT = 32


class DaqpBackend(Backend):
    name = "daqp"
    exact = True
    needs_pd = True
    supports_time_limit = True
    keeps_working_sets = True

    def __init__(self, tolerances=DEFAULT_TOLERANCES) -> None:
        super().__init__(tolerances)
        self._models: dict[int, OrderedDict[tuple, _Workspace]] = {}
        #: per slot, the kept Hessians (QP.kept_H) recognised before: id -> (a weak reference
        #: to the array, the key of its numbers, a weak reference to their workspace, and the
        #: workspace's numbers then: a workspace refactorised for another Hessian has new ones)
        self._kept: dict[int, dict[int, tuple]] = {}

    def _recalled(self, slot: int, H: np.ndarray) -> tuple[tuple, _Workspace] | None:
        """The key and workspace that kept Hessian ``H`` was recognised as in ``slot``, while
        that workspace is under that key and holds those numbers (not refactorised since)."""
        known = self._kept.get(slot, {}).get(id(H))
        if known is None or known[0]() is not H:
            return None
        ws = known[2]()
        if ws is None or ws.H is not known[3] or self._models.get(slot, {}).get(known[1]) is not ws:
            return None
        return known[1], ws

    def _find(self, slot: int, H: np.ndarray, n: int, m: int) -> tuple[tuple, _Workspace | None, bool]:
        """The key of ``H``'s numbers in ``slot`` (with ``m`` rows), their workspace or
        ``None``, and whether ``H`` was recognised: a kept Hessian recognised before by its
        identity (:attr:`QP.kept_H`: its numbers do not change), any other by its fingerprint
        and then its numbers."""
        recalled = self._recalled(slot, H)
        if recalled is not None and recalled[0][1] == m:
            return (*recalled, True)
        key = (n, m, fingerprint(H))
        ws = self._models.get(slot, {}).get(key)
        if ws is not None and not ws.H.matches(H):
            ws = None  # a hash collision
        return key, ws, False

    def _recognise(self, slot: int, H: np.ndarray, key: tuple, ws: _Workspace) -> None:
        """Keep kept Hessian ``H`` as recognised: ``ws`` under ``key`` holds its numbers (the
        callers call it when :meth:`_find` did not recall it so)."""
        kept = self._kept.setdefault(slot, {})
        if len(kept) >= 2 * HESSIANS_PER_SLOT:
            del kept[next(iter(kept))]  # the oldest
        kept[id(H)] = (weakref.ref(H), key, weakref.ref(ws), ws.H)

    def has_working_set(self, slot: int, H: np.ndarray, m: int) -> bool:
        if not self._models.get(slot):
            return False
        key, ws, recalled = self._find(slot, H, H.shape[0], max(m, 1))  # (an empty A is one void row)
        if ws is None:
            return False
        if not recalled:
            self._recognise(slot, H, key, ws)  # (H is a kept Hessian: the solve finds it by its identity)
        return True

    def solve(self, qp: QP, *, slot=0, y0=None, active=None, max_iter=None, time_limit=None) -> QPResult:
        n, C = qp.g.size, qp.C
        m = C.shape[0]
        void = None
        if m == 0:  # daqp 0.11 cannot update an empty A in place: keep one void row 0 y in R
            void = _void_row(n)
            C = void[0]
            b = np.concatenate((qp.lb, _VOID_LOW, qp.ub, _VOID_HIGH))
            active = None if active is None else (_VOID_CODE, active[1])
            m = 1
        else:
            b = np.concatenate((qp.lb, qp.l, qp.ub, qp.u))  # [lower; upper] of [bounds; rows], in one array
        b = b.clip(-_DAQP_INF, _DAQP_INF)  # (the method: the function np.clip costs twice as much)
        bl, bu = b[:n + m], b[n + m:]
        eq = bl == bu
        equalities = eq.tobytes()  # (bytes: compared and searched at C speed)
        if not (C.flags.c_contiguous and C.flags.writeable):  # (DAQP takes writeable buffers only)
            C = np.array(C, order="C")
        # eps_prox = 0: no automatic proximal iterations.  They bias an ill-conditioned but
        # regular H (a 1e-6 weight beside a 1e6 one); hmt regularises singular levels itself.
        settings = (int(max_iter) if max_iter else _ITERATION_LIMIT, float(time_limit or 0.0)) if max_iter or time_limit \
            else _NO_LIMITS
        t0 = time.perf_counter()
        models = self._models.get(slot)
        if models is None:
            models = self._models[slot] = OrderedDict()
        H = qp.H if qp.H.flags.c_contiguous else np.ascontiguousarray(qp.H)
        key, ws, recalled = self._find(slot, H, n, m)
        if ws is None and len(models) >= HESSIANS_PER_SLOT:
            _, ws = models.popitem(last=False)  # the least recently used one, refactorised
            if ws.shape != (n, m):
                ws = None
            else:
                ws.H = None
        # the working set to start from: the guessed activations (rows of equal sides active
        # and immutable whatever their code), else the workspace's last one when it had the
        # same equalities, else none but the equalities
        if active is None and ws is not None and ws.eq == equalities:
            sense = None
        else:
            sense = np.zeros(n + m, dtype=_SENSE) if active is None else \
                _SENSE_OF_CODE[np.concatenate((active[1], active[0])) + 1]
            if b"\x01" in equalities:
                sense[eq] = _ACTIVE | _IMMUTABLE
        if ws is not None:
            model = ws.model
            if ws.settings != settings:
                model.settings = {"iter_limit": settings[0], "time_limit": settings[1], "eps_prox": 0.0}
                ws.settings = settings
            new_H = ws.H is None
            A = None if (void is not None and ws.A is void[1]) or ws.A.matches(C) else C
            warm = sense is None
            flag = model.update(H=H if new_H else None, f=qp.g, A=A, bupper=bu, blower=bl, sense=sense)
            if new_H:
                ws.H = Bits(H)
            if A is not None:
                ws.A = Bits(A) if void is None else void[1]
            ws.eq = equalities
        else:
            model = daqp.Model()
            model.settings = {"iter_limit": settings[0], "time_limit": settings[1], "eps_prox": 0.0}
            kw = {"primal_start": np.asarray(y0, dtype=float)} if (y0 is not None and active is None) else {}
            flag, _ = model.setup(H, qp.g, C, bu, bl, sense, **kw)
            ws = _Workspace(model, (n, m), equalities, Bits(H), Bits(C) if void is None else void[1], settings)
            warm = False
        models.pop(key, None)
        if flag < 0:
            return QPResult(None, Status.FAILED, 0, time.perf_counter() - t0, f"daqp setup failed: {exitflag_words(flag)}")
        models[key] = ws  # the most recently used
        if qp.kept_H and H is qp.H and not recalled:
            self._recognise(slot, H, key, ws)
        x, _, exitflag, info = model.solve()
        iterations = info["iterations"]
        if exitflag <= 0 and warm and exitflag not in _LIMITS:
            # from the working set of the last solve: try once from none (not after the
            # caller's iteration or time limit: that would spend it twice)
            cold = np.zeros(n + m, dtype=_SENSE)
            cold[eq] = _ACTIVE | _IMMUTABLE
            if model.update(sense=cold) >= 0:
                x, _, exitflag, info = model.solve()
                iterations += info["iterations"]
        dt = time.perf_counter() - t0
        if exitflag > 0:
            # (DAQP's multipliers: [bounds; rows], negative at a lower side, as QPResult's)
            return QPResult(x, Status.OPTIMAL, iterations, dt, multipliers=info["lam"])
        models.pop(key, None)  # do not warm start from a failed working set
        status = _EXITFLAGS.get(exitflag, Status.FAILED)
        return QPResult(None, status, iterations, dt, f"daqp: {exitflag_words(exitflag)}")
