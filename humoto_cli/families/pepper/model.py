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

from dataclasses import dataclass, field

import numpy as np

from ...core.hierarchy import Hierarchy, Solution
from ...errors import NonFiniteData
from ...mpc.triple_integrator import acceleration_response, jerk_matrices
from ..base import Forcing
from .motion_plan import Horizons, MotionPlan
from .two_point_mass import Condensed, Horizon, Limits, PepperStep, TwoPointMass, condensed, regions, state_vector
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
    solution: Solution | None  # None: the state after the last step
    horizon: Horizon | None
    program_step: PepperStep | None
    hierarchy: Hierarchy | None = None
    step_s: float = 0.0
    disturbance: dict | None = None  # what disturbed the robot at t (humoto_cli.families.disturbances)
    wheel_setup: tuple[np.ndarray, float] | None = field(default=None, repr=False)  # the wheel matrix and speed limit
    _values: dict | None = field(default=None, repr=False)
    _command: np.ndarray | None = field(default=None, repr=False)
    _wheels: np.ndarray | None = field(default=None, repr=False)

    @property
    def wheels(self) -> np.ndarray:
        """The wheel speeds at ``t`` (rad/s), from the base velocity and ω (made when asked for)."""
        if self._wheels is None:
            self._wheels = wheel_speeds(self.wheel_setup[0], self.state.yaw, self.state.base[:, 1], self.angular_velocity)
        return self._wheels

    @property
    def wheels_saturated(self) -> np.ndarray:
        """Which wheels turn faster than the robot's limit."""
        return saturated(self.wheels, self.wheel_setup[1])

    def values(self) -> dict[str, np.ndarray]:
        """The step's planned positions and CoP at the solution (2N each, world), evaluated
        once, when first asked for (the log's plan: :meth:`PepperStep.values`)."""
        if self._values is None:
            self._values = self.program_step.values(self.solution.chi)
        return self._values

    def jerks(self) -> np.ndarray:
        """The base and body jerks [x, y] of the first interval at the solution (4,), evaluated
        once (:meth:`PepperStep.command`)."""
        if self._command is None:
            self._command = self.program_step.command(self.solution.chi)
        return self._command

    def plan(self) -> dict[str, np.ndarray]:
        """The solution over the horizon (world): base, body and CoP at each interval's end."""
        v = self.values()
        return {name: v[name].reshape(-1, 2) for name in ("base_position", "body_position", "cop")}


class PepperModel:
    def __init__(self, config: PepperConfig, initial: PepperState, plan: MotionPlan) -> None:
        self.config = config
        self.state = initial
        self.plan = plan
        self.t_ms = 0
        self.k = 0
        # what every step uses, made once: the condensed tables (v2's depend on the headings:
        # condensed at every step), the regions, the motion's horizons, the CoP rows, the
        # advance over T_s
        self._T = config.T_ms / 1000
        self._Ts = config.Ts_ms / 1000
        self._end_ms = round(plan.duration * 1000)
        self._condensed = None if config.version == "v2" else condensed(config.version, config.model, self._T, config.N)
        self._regions = regions(config.limits, config.N)
        self._horizons = Horizons(plan, config.N, self._T, config.Ts_ms)
        self._horizons.horizon(self.t_ms, initial.yaw)  # the motion's horizons, before the run
        self._cop_rows = tuple(r.tolist() for r in config.model.cop_rows())
        self._body_height = config.model.body_height
        self._wheel_setup = (config.wheel_matrix, config.max_wheel_velocity)
        A, B = jerk_matrices(self._Ts)
        self._advance = np.vstack([A.T, B.T])  # (4, 3)
        self._xj = np.empty((4, 4))  # scratch: the states and jerks of both masses

    @property
    def t(self) -> float:
        return self.t_ms / 1000

    def form(self) -> PepperStep | None:
        """The horizon and the condensed model of the current step; ``None`` when the motion
        is over."""
        cfg, st = self.config, self.state
        if self.t_ms >= self._end_ms:
            return None
        x = state_vector(st.base, st.body)
        if not np.isfinite(x).all():
            raise NonFiniteData(f"step {self.k} (t = {self.t:g} s): the state is not finite")
        T = self._T
        thetas, vel, pos, _, headings = self._horizons.row(self.t_ms, st.yaw)
        horizon = Horizon(T, thetas, vel, pos, headings)
        tables = self._condensed if self._condensed is not None else Condensed(cfg.version, cfg.model, T, cfg.N, thetas)  # v2: per step
        return tables.form_step(horizon, x, self._regions)

    def _record(self, step: PepperStep | None, solution: Solution | None) -> PepperRecord:
        st = self.state
        (s_x, s_v, s_a), (s_y, s_vy, s_ay) = st.base.tolist()
        (d_x, d_v, d_a), (d_y, d_vy, d_ay) = st.body.tolist()
        (p0, p1, p2), (q0, q1, q2) = self._cop_rows
        cop = np.array([s_x + ((p0 * s_x + p1 * s_v + p2 * s_a) + (q0 * d_x + q1 * d_v + q2 * d_a)),  # c_s + (p - c_s)
                        s_y + ((p0 * s_y + p1 * s_vy + p2 * s_ay) + (q0 * d_y + q1 * d_vy + q2 * d_ay))])
        return PepperRecord(self.k, self.t, st, self._body_height, self.plan.at(self.t).angular_velocity, cop,
                            solution, None if step is None else step.horizon, step, wheel_setup=self._wheel_setup)

    def record(self, step: PepperStep, solution: Solution) -> PepperRecord:
        return self._record(step, solution)

    def advance(self, record: PepperRecord, command: dict | None = None, forcing: tuple[Forcing, ...] = ()) -> None:
        """Move by ``T_s`` under ``command`` (default: the record's, :meth:`command`); an
        external force on the base adds :func:`acceleration_response` to it."""
        Ts = self._Ts
        # integrate_jerk over T_s of both masses, one product [x | j] [A(T_s)ᵀ; B(T_s)ᵀ]
        xj = self._xj
        xj[:2, :3], xj[2:, :3] = self.state.base, self.state.body
        if command is None:  # the record's: [base; body] jerks [x, y], as :meth:`command` splits them
            xj[:, 3] = record.jerks()
        else:
            xj[:2, 3], xj[2:, 3] = command["base_jerk"], command["body_jerk"]
        new = xj @ self._advance
        base, body = new[:2], new[2:]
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
        j = record.jerks()
        return {"base_jerk": j[:2], "body_jerk": j[2:]}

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
