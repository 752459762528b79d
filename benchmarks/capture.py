"""The QPs hmt hands its backend during a closed-loop run, and raw DAQP on exactly those QPs.

:class:`Capturing` wraps a backend and keeps a copy of every QP it is given (for method ``qp``
the one QP of the step, for ``lexicographic`` each level's QP) with its workspace slot;
:func:`capture` runs a scenario through it and returns each step's hierarchy and QPs.
:class:`RawDaqp` replays them as a user of DAQP would write the loop: one ``daqp.Model`` per
slot, ``update`` when the sizes repeat, ``setup`` otherwise, then ``solve``.
"""

from __future__ import annotations

import copy
import dataclasses
import time
from ctypes import c_int

import daqp
import numpy as np

from humoto_cli.sim.loop import Collect, run
from humoto_cli.solvers import Solver
from humoto_cli.solvers.backends.base import Backend

_ACTIVE_IMMUTABLE = 1 | 4  # DAQP's sense bits of an equality row
_DAQP_INF = 1e30


class Capturing(Backend):
    """A backend that records every QP (a copy), its slot and the answer it returned."""

    def __init__(self, inner: Backend) -> None:
        super().__init__(inner.tolerances)
        self.inner = inner
        self.name, self.exact, self.needs_pd = inner.name, inner.exact, inner.needs_pd
        self.supports_time_limit = inner.supports_time_limit
        self.calls: list = []

    def solve(self, qp, *, slot=0, **options):
        kept = copy.deepcopy(qp)
        result = self.inner.solve(qp, slot=slot, **options)
        self.calls.append((slot, kept, result.y))
        return result


def capture(scenario) -> tuple[list, list[list]]:
    """The records of one run of ``scenario`` and, per step, its ``(slot, QP, answer)`` list."""
    settings = scenario.solver
    backend = Capturing(Solver(settings.method, settings.backend, options=settings.options).backend)
    per_step: list[list] = []

    class Steps(Collect):
        def step(self, record) -> None:
            super().step(record)
            per_step.append(backend.calls[:])
            backend.calls.clear()

    keep = Steps()
    run(dataclasses.replace(scenario, solver=dataclasses.replace(settings, backend=backend)), [keep])
    return keep.records, per_step


def _daqp_data(qp):
    """``(H, f, A, bupper, blower, sense)`` of a captured QP as DAQP takes them."""
    C, l, u = qp.C, qp.l, qp.u
    if qp.m == 0:  # daqp cannot update an empty A in place: one void row
        C, l, u = np.zeros((1, qp.n)), np.array([-np.inf]), np.array([np.inf])
    bu = np.clip(np.concatenate([qp.ub, u]), -_DAQP_INF, _DAQP_INF)
    bl = np.clip(np.concatenate([qp.lb, l]), -_DAQP_INF, _DAQP_INF)
    sense = np.zeros(bu.size, dtype=c_int)
    sense[bl == bu] = _ACTIVE_IMMUTABLE
    return np.array(qp.H, dtype=float), np.array(qp.g, dtype=float), np.ascontiguousarray(C, dtype=float), bu, bl, sense


class RawDaqp:
    """DAQP on a run's captured QPs with one persistent model per slot."""

    def __init__(self, per_step: list[list]) -> None:
        self.steps = [[(slot, _daqp_data(qp)) for slot, qp, _ in calls] for calls in per_step]
        self.answers = [y for calls in per_step for _, _, y in calls]

    def run(self) -> tuple[list[float], float]:
        """One pass over the run: per step the wall time of its DAQP calls, and the largest
        difference between DAQP's answers and those hmt's backend returned."""
        models: dict[int, tuple] = {}
        times, answers = [], []
        settings = {"eps_prox": 0.0}
        for calls in self.steps:
            t0 = time.perf_counter()
            for slot, (H, f, A, bu, bl, sense) in calls:
                held = models.get(slot)
                if held is not None and held[1] == A.shape:  # warm: the previous working set
                    model = held[0]
                    model.update(H=H, f=f, A=A, bupper=bu, blower=bl,
                                 sense=None if np.array_equal(held[2], sense) else sense)
                else:
                    model = daqp.Model()
                    model.settings = settings
                    model.setup(H, f, A, bu, bl, sense)
                models[slot] = (model, A.shape, sense)
                answers.append(np.array(model.solve()[0]))
            times.append(time.perf_counter() - t0)
        return times, max((float(np.max(np.abs(a - b), initial=0.0)) for a, b in zip(answers, self.answers)
                           if b is not None), default=0.0)

    def distinct_hessians(self) -> int:
        return len({data[0].tobytes() for calls in self.steps for _, data in calls})
