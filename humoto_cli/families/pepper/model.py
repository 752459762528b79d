"""Pepper's plant and controller model of one closed-loop run (manual Part III), as the
original's loop runs it.

Every control period ``T_s`` the generic loop (:mod:`humoto_cli.sim.loop`) asks it to

1. :meth:`PepperModel.form`: preview ``N`` intervals of the motion (:mod:`.motion_plan`):
   headings, velocity and position references; condense the model in the spec's version
   (:mod:`.two_point_mass`);
2. (the loop forms the spec's hierarchy and solves it, hot started from the previous
   solution and active set shifted by one interval);
3. :meth:`PepperModel.advance`: base and body move by ``T_s`` under the jerks of the first
   interval, and the heading by the commanded turn ``∫ ω dt`` over ``T_s``.

Every version is advanced by the same physical jerks, so their closed loops differ only by
what their numerics make of the same problem.  Frames: world (x forward at yaw 0, y left,
z up), metres, seconds, radians.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ...core.hierarchy import Hierarchy, Solution
from ...errors import NonFiniteData
from ...mpc.triple_integrator import acceleration_response
from ..base import Forcing
from .motion_plan import MotionPlan
from .two_point_mass import Horizon, Limits, PepperStep, TwoPointMass, advance, form_step
from .wheels import saturated, wheel_speeds


@dataclass(frozen=True)
class PepperState:
    """Base and body states ``(2, 3)`` (axis x/y; position, velocity, acceleration; world)
    and the heading of the base (rad)."""

    base: np.ndarray
    body: np.ndarray
    yaw: float


@dataclass(frozen=True)
class PepperConfig:
    model: TwoPointMass
    version: str
    N: int
    T_ms: int
    Ts_ms: int
    limits: Limits
    wheel_matrix: np.ndarray  # (wheels, 3)
    max_wheel_velocity: float


@dataclass
class PepperRecord:
    """One control step: the state at ``t``, the motion commanded then and the solve (for the
    state after the last step: no solution, no horizon)."""

    step: int
    t: float
    state: PepperState
    body_height: float  # m, constant
    angular_velocity: float  # the commanded ω at t (rad/s)
    cop: np.ndarray  # the CoP at t (world) from the state: c_s + D_ps x_s + D_pd x_d
    wheels: np.ndarray  # wheel speeds at t (rad/s)
    wheels_saturated: np.ndarray
    solution: Solution | None  # None: the state after the last step
    horizon: Horizon | None
    program_step: PepperStep | None
    hierarchy: Hierarchy | None = None
    step_s: float = 0.0
    disturbance: dict | None = None  # what disturbed the robot at t (humoto_cli.families.disturbances)
    _plan: dict | None = field(default=None, repr=False)

    def plan(self) -> dict[str, np.ndarray]:
        """The solution over the horizon (world): base, body and CoP at each interval's end."""
        if self._plan is None:
            chi, e = self.solution.chi, self.program_step.expressions
            self._plan = {name: e[name].value(chi).reshape(-1, 2) for name in ("base_position", "body_position", "cop")}
        return self._plan


class PepperModel:
    def __init__(self, config: PepperConfig, initial: PepperState, plan: MotionPlan) -> None:
        self.config = config
        self.state = initial
        self.plan = plan
        self.t_ms = 0
        self.k = 0

    @property
    def t(self) -> float:
        return self.t_ms / 1000

    def form(self) -> PepperStep | None:
        """The horizon and the condensed model of the current step; ``None`` when the motion
        is over."""
        cfg, st = self.config, self.state
        if self.t_ms >= round(self.plan.duration * 1000):
            return None
        if not (np.all(np.isfinite(st.base)) and np.all(np.isfinite(st.body))):
            raise NonFiniteData(f"step {self.k} (t = {self.t:g} s): the state is not finite")
        T = cfg.T_ms / 1000
        thetas, vel, pos, _ = self.plan.horizon(self.t, st.yaw, cfg.N, T)
        horizon = Horizon(T, thetas, vel, pos)
        step = form_step(cfg.version, cfg.model, horizon, st.base, st.body, cfg.limits)
        step.horizon = horizon
        return step

    def _record(self, step: PepperStep | None, solution: Solution | None) -> PepperRecord:
        cfg, st = self.config, self.state
        omega = self.plan.at(self.t).angular_velocity
        cop = st.base[:, 0] + cfg.model.cop_offset(st.base, st.body)
        wheels = wheel_speeds(cfg.wheel_matrix, st.yaw, st.base[:, 1], omega)
        return PepperRecord(self.k, self.t, st, cfg.model.body_height, omega, cop, wheels,
                            saturated(wheels, cfg.max_wheel_velocity), solution, None if step is None else step.horizon, step)

    def record(self, step: PepperStep, solution: Solution) -> PepperRecord:
        return self._record(step, solution)

    def advance(self, record: PepperRecord, command: dict | None = None, forcing: tuple[Forcing, ...] = ()) -> None:
        """Move by ``T_s`` under ``command`` (default: the record's, :meth:`command`); an
        external force on the base adds :func:`acceleration_response` to it."""
        command = self.command(record) if command is None else command
        Ts = self.config.Ts_ms / 1000
        base, body = advance(self.state.base, self.state.body, command["base_jerk"], command["body_jerk"], Ts)
        for f in forcing:
            base = base + f.effect(acceleration_response, Ts)
        self.state = PepperState(base, body, self.state.yaw + self.plan.turned(self.t, self.t + Ts))
        self.t_ms += self.config.Ts_ms
        self.k += 1

    # -- disturbances (humoto_cli.families.disturbances) -------------------------------------------
    #: the measured state's components, each [x, y] (world)
    MEASURED = tuple(f"{mass}_{d}" for mass in ("base", "body") for d in ("position", "velocity", "acceleration"))
    #: the disturbances it takes
    DISTURBANCES = frozenset({"push", "force", "noise", "delay"})

    def command(self, record: PepperRecord) -> dict:
        """What the robot applies from a step's plan: the base and body jerks of the first interval."""
        e, chi = record.program_step.expressions, record.solution.chi
        return {"base_jerk": e["base_jerk"].value(chi)[:2], "body_jerk": e["body_jerk"].value(chi)[:2]}

    def measured(self) -> dict[str, np.ndarray]:
        st = self.state
        return {name: (st.base if i < 3 else st.body)[:, i % 3].copy() for i, name in enumerate(self.MEASURED)}

    def observe(self, measured: dict[str, np.ndarray]) -> None:
        """Form the next step from ``measured`` (the components of :meth:`measured`)."""
        base, body = np.empty((2, 3)), np.empty((2, 3))
        for i, name in enumerate(self.MEASURED):
            (base if i < 3 else body)[:, i % 3] = measured[name]
        self.state = PepperState(base, body, self.state.yaw)

    def push(self, velocity: np.ndarray) -> None:
        """The base velocity jumps by ``velocity`` [x, y] (m/s); the body's does not."""
        base = self.state.base.copy()
        base[:, 1] += velocity
        self.state = PepperState(base, self.state.body, self.state.yaw)

    def last(self) -> PepperRecord:
        """The state after the last control step (no solution)."""
        return self._record(None, None)
