"""The linear family's MPC and closed loop.

Over the horizon of ``N`` sampling intervals of ``T`` s the decision vector is the stacked
controls ``v_u = (u_0 .. u_{N-1})``, each held over its interval.  Condensing (manual Part I,
3.3-3.6, :mod:`humoto_cli.mpc.condensing`) gives the predicted states at the ends of the
intervals and the outputs there (with the control of the interval that ends)::

    v_x = (x_1 .. x_N) = U_x x_0 + U_u v_u
    v_y = (y_1 .. y_N) = O_x x_0 + O_u v_u,   y_{k+1} = C x_{k+1} + D u_k = C A x_k + (C B + D) u_k

Every named state, control and output is an expression of ``v_u`` with one period of
``size`` rows per interval (layout ``interval``: a hot start drops the first interval and
appends zeros).  References are sampled at the ends of the intervals, ``t + (k + 1) T``.

Every control period ``T_s`` the plant moves by ``x ← A_s x + B_s u_0`` (the first control
of the plan, held over ``T_s``).  Time is kept in integer milliseconds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from ...core.hierarchy import Hierarchy, Solution
from ...errors import NonFiniteData
from ...mpc.affine import INTERVAL, Affine, Layout
from ...mpc.condensing import condense_output, condense_time_invariant
from .system import LinearSystem, Signal

#: the name of the decision vector's one block, the stacked controls
CONTROLS = "u"


def interval_rows(N: int, width: int, signal: Signal) -> np.ndarray:
    """The rows of ``signal`` in a vector stacking ``N`` periods of ``width`` rows."""
    return (np.arange(N)[:, None] * width + signal.offset + np.arange(signal.size)).ravel()


@dataclass(frozen=True)
class Prediction:
    """One signal over the horizon: ``X x_0 + U v_u`` (rows ``(N, size)`` stacked)."""

    X: np.ndarray
    U: np.ndarray
    layout: Layout

    def at(self, x0: np.ndarray) -> Affine:
        return Affine(self.U, self.X @ x0, self.layout)


def predictions(system: LinearSystem, N: int) -> dict[str, Prediction]:
    """Every named signal of ``system`` as a function of ``x_0`` and ``v_u`` (see above)."""
    n, m, p = system.n, system.m, system.p
    Ux, Uu = condense_time_invariant(system.A, system.B, N)
    CA, CBD = system.C @ system.A, system.C @ system.B + system.D
    Ox, Ou = condense_output(np.broadcast_to(CA, (N, p, n)), np.broadcast_to(CBD, (N, p, m)), Ux, Uu)
    Iu, Zu = np.eye(N * m), np.zeros((N * m, n))
    out = {}
    for sigs, width, X, U in ((system.states, n, Ux, Uu), (system.controls, m, Zu, Iu), (system.outputs, p, Ox, Ou)):
        for s in sigs:
            rows = interval_rows(N, width, s)
            out[s.name] = Prediction(X[rows], U[rows], Layout(INTERVAL, s.size, s.components))
            out[s.name].U.setflags(write=False)  # the same matrix at every step: the program compiles it once
    return out


@dataclass(frozen=True)
class LinearStep:
    """One control step: the state ``x`` at ``t`` and what its tasks are built from."""

    t: float
    x: np.ndarray
    variables: dict[str, int]
    layouts: dict[str, Layout]
    expressions: dict[str, Affine]
    regions: Mapping[str, tuple[np.ndarray, np.ndarray]]
    references: dict[str, np.ndarray]

    def plan(self, chi: np.ndarray) -> dict[str, np.ndarray]:
        """Every named signal over the horizon under the plan ``chi``, ``(N, size)``."""
        return {name: e.value(chi).reshape(-1, e.layout.width) for name, e in self.expressions.items()}


@dataclass
class LinearRecord:
    """The state ``x`` at ``t``, the control ``u`` held from ``t`` and the solve (``None``
    for the last state, which holds the last control applied), of a run of ``plant``."""

    plant: LinearPlant
    step: int
    t: float
    x: np.ndarray
    u: np.ndarray
    solution: Solution | None
    program_step: LinearStep | None
    hierarchy: Hierarchy | None = None
    step_s: float = 0.0
    disturbance: dict | None = None  # what disturbed the system at t (humoto_cli.families.disturbances)


@dataclass(frozen=True)
class LinearPlant:
    """What every run of a compiled scenario shares: the system, the horizon, its
    predictions, the regions (boxes tiled over the horizon) and the references (name ->
    value at a time)."""

    system: LinearSystem
    N: int
    T_ms: int
    Ts_ms: int
    duration_ms: int
    predictions: dict[str, Prediction]
    regions: dict[str, tuple[np.ndarray, np.ndarray]]
    references: dict[str, Callable[[float], np.ndarray]]

    def form(self, t_ms: int, x: np.ndarray) -> LinearStep:
        t, T = t_ms / 1000, self.T_ms / 1000
        ends = t + T * np.arange(1, self.N + 1)
        refs = {name: np.concatenate([value(te) for te in ends]) for name, value in self.references.items()}
        m = self.system.m
        return LinearStep(t, x, {CONTROLS: self.N * m}, {CONTROLS: Layout(INTERVAL, m)},
                          {name: p.at(x) for name, p in self.predictions.items()}, self.regions, refs)


class LinearModel:
    """The plant at its state, stepped by the closed loop (:class:`~humoto_cli.families.base.Model`)."""

    def __init__(self, plant: LinearPlant, x0: np.ndarray) -> None:
        self.plant = plant
        self.x = np.asarray(x0, dtype=float)
        self.u = np.zeros(plant.system.m)  # the control held (zero before the first)
        self.k = 0

    @property
    def t_ms(self) -> int:
        return self.k * self.plant.Ts_ms

    @property
    def t(self) -> float:
        return self.t_ms / 1000

    def form(self) -> LinearStep | None:
        if self.t_ms >= self.plant.duration_ms:
            return None
        if not np.all(np.isfinite(self.x)):
            raise NonFiniteData(f"step {self.k} (t = {self.t:g} s): the state is not finite")
        return self.plant.form(self.t_ms, self.x)

    def record(self, step: LinearStep, solution: Solution) -> LinearRecord:
        return LinearRecord(self.plant, self.k, step.t, self.x, solution.chi[:self.plant.system.m].copy(), solution, step)

    def advance(self, record: LinearRecord, command: np.ndarray | None = None, forcing: tuple = ()) -> None:
        """``x ← A_s x + B_s u`` under ``command`` (default: the record's first control)."""
        u = record.u if command is None else command
        self.x = self.plant.system.step(self.x, u)
        self.u = u
        self.k += 1

    # -- disturbances (humoto_cli.families.disturbances): noise on the states, a delay; a push
    # changes the state named ``velocity`` (2 components) if there is one; no force (no mass)
    @property
    def DISTURBANCES(self) -> frozenset[str]:
        pushable = any(s.name == "velocity" and s.size == 2 for s in self.plant.system.states)
        return frozenset({"noise", "delay"} | ({"push"} if pushable else set()))

    @property
    def MEASURED(self) -> tuple[str, ...]:
        """Every state signal, by its name."""
        return tuple(s.name for s in self.plant.system.states)

    def command(self, record: LinearRecord) -> np.ndarray:
        return record.u

    def measured(self) -> dict[str, np.ndarray]:
        return {s.name: self.x[s.rows].copy() for s in self.plant.system.states}

    def observe(self, measured: dict[str, np.ndarray]) -> None:
        x = np.empty_like(self.x)
        for s in self.plant.system.states:
            x[s.rows] = measured[s.name]
        self.x = x

    def push(self, velocity: np.ndarray) -> None:
        """The state ``velocity`` jumps by ``velocity`` (its units)."""
        x = self.x.copy()
        x[next(s for s in self.plant.system.states if s.name == "velocity").rows] += velocity
        self.x = x

    def last(self) -> LinearRecord:
        return LinearRecord(self.plant, self.k, self.t, self.x, self.u, None, None)
