"""The walking plant and controller model of one closed-loop run (WPG v.04, and WPG v.03
with an external wrench), as Humoto's wpg04 loop runs it.

Every control period ``T_s`` the generic loop (:mod:`humoto_cli.sim.loop`) asks the model to

1. :meth:`WalkingModel.form`: preview the stances over ``N`` intervals
   (:mod:`.preview_horizon`) and condense the model (:mod:`.walking_mpc`, or
   :mod:`.wrench_walking_mpc` for WPG v.03); when the final double support can no longer
   fill the horizon the run is over;
2. (the loop forms the spec's hierarchy and solves it, hot started from the previous plan
   shifted by the layouts of the step);
3. :meth:`WalkingModel.advance`: the stance state machine and the CoM move by ``T_s`` of the
   first interval under its planned CoP (1.19) or CoM jerk (3.14); at the start of a TDS the
   swinging foot lands where the plan put it; during a single support the swing foot
   follows the cubic of 2.7.

Frames: world (x forward, y left, z up), metres, yaw in rad, time in seconds (integer
milliseconds inside, as the state machine counts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Callable

import numpy as np

from ...core.hierarchy import Solution
from ...errors import NonFiniteData
from ...mpc.triple_integrator import acceleration_response
from .feet import FootParameters
from ..base import Forcing
from .point_mass import cop_position_model, cop_row, force_response, omega
from .preview_horizon import PreviewHorizon, WalkReferences, preview_cache, preview_horizon
from .stance_fsm import GaitTiming, StanceFSM, StanceType
from .swing_foot import SwingState, swing_step
from .walking_mpc import WalkingStep, form_step
from .wrench import Environment
from .wrench_forecast import WrenchTracker, wrenches
from .wrench_walking_mpc import WrenchForecast, advance as jerk_advance, cop_of_state, form_step as wrench_step

_SS = (StanceType.LSS, StanceType.RSS)


@lru_cache(maxsize=64)
def _transition(Ts: float, w: float, interval: float):
    """The CoM over ``Ts`` of an interval of length ``interval`` (1.19), cached per pattern."""
    return cop_position_model(Ts, w, interval=interval)


@dataclass(frozen=True)
class Foot:
    position: np.ndarray  # [x, y, z] world
    yaw: float


@dataclass(frozen=True)
class WalkingState:
    """CoM state ``[x ẋ ẍ y ẏ ÿ]`` at the constant height, the feet, the stance."""

    cstate: np.ndarray
    com_height: float
    feet: dict[str, Foot]
    stance: StanceType
    next_stance: StanceType | None = None

    def __init__(self, cstate: np.ndarray, com_height: float, feet: dict[str, Foot], stance: StanceType,
                 next_stance: StanceType | None = None) -> None:
        # (frozen: the fields are written once, here, without the generated __init__'s
        # object.__setattr__ per field: every control step makes one)
        self.__dict__.update(cstate=cstate, com_height=com_height, feet=feet, stance=stance, next_stance=next_stance)

    def support_position(self) -> np.ndarray:
        """The support foot (SS), midway between the feet (DS), the coming support (TDS):
        made once per state (a step's form and advance both ask), read-only."""
        made = self.__dict__.get("_support")
        if made is None:
            s = self.next_stance if self.stance is StanceType.TDS else self.stance
            if s is StanceType.LSS:
                made = self.feet["left"].position[:2].copy()
            elif s is StanceType.RSS:
                made = self.feet["right"].position[:2].copy()
            else:
                made = (self.feet["left"].position[:2] + self.feet["right"].position[:2]) / 2
            made.setflags(write=False)
            self.__dict__["_support"] = made
        return made


@dataclass(frozen=True)
class WalkingConfig:
    feet: FootParameters
    timing: GaitTiming
    N: int
    T_ms: int
    Ts_ms: int
    Ttds_ms: int
    yaw_increment: float
    step_height: float
    gravity: float
    # WPG v.03 (control com_jerk): robot mass (kg), how the wrench enters, the environment
    mass: float | None = None
    wrench: str = "predicted"  # | "decision"
    prediction: str = "constant"  # | "linear"
    object_offset: str = "constant"  # | "predicted_com"
    environment: Environment = field(default_factory=Environment)
    parametrisation: str = "cop"  # WPG v.04: the solver's variables, cop | dcm | auto (:mod:`.dcm`)


@dataclass(frozen=True)
class Support:
    """The support region holding the CoP at an instant: its frame and the CoP bounds in it."""

    phase: StanceType
    position: np.ndarray
    yaw: float
    lower: np.ndarray
    upper: np.ndarray

    def __init__(self, phase: StanceType, position: np.ndarray, yaw: float, lower: np.ndarray, upper: np.ndarray) -> None:
        # (frozen: written once, here, as WalkingState: every control step makes one or two)
        self.__dict__.update(phase=phase, position=position, yaw=yaw, lower=lower, upper=upper)


@dataclass
class StepRecord:
    """One control step: the state at ``t`` and what the controller decided from it (for the
    state after the last step: no solution, no preview)."""

    step: int
    t: float
    state: WalkingState
    cop: np.ndarray  # the CoP at t (world), the end point of the previous interval's plan
    support: Support
    swing: tuple[str, SwingState] | None
    solution: Solution | None
    program_step: WalkingStep | None
    step_s: float = 0.0
    wrench: np.ndarray | None = None  # WPG v.03: the wrench acting at t (f, n) on the CoM, world
    disturbance: dict | None = None  # what disturbed the robot at t (humoto_cli.families.disturbances)
    _plan: dict | None = field(default=None, repr=False)  # plan(), once made

    @property
    def preview(self) -> PreviewHorizon | None:
        return None if self.program_step is None else self.program_step.preview

    @property
    def references(self) -> dict[str, np.ndarray] | None:
        """The step's references (:attr:`.walking_mpc.WalkingStep.references`), ``None``
        after the last step."""
        return None if self.program_step is None else self.program_step.references

    def wrench_prediction(self) -> np.ndarray | None:
        """WPG v.03: the wrench of the plan at the end of each interval (N, 6)."""
        if self.solution is None or "wrench" not in self.program_step.expressions:
            return None
        planar = self.program_step.expressions["wrench"].value(self.solution.chi)
        return wrenches(planar, self.program_step.references["wrench_fz"])

    def feet(self) -> dict[str, Foot]:
        feet = dict(self.state.feet)
        if self.swing is not None:  # the swinging foot where the swing trajectory has it
            side, sw = self.swing
            feet[side] = Foot(sw.position, feet[side].yaw)
        return feet

    def plan_start(self) -> tuple[np.ndarray, np.ndarray | None]:
        """Row 0 of the plan's ``cop`` and ``footsteps`` (:meth:`plan`; the footstep ``None``
        when the horizon has none): a plan that makes its parts when read
        (:class:`.dcm.Plan`) makes them from its matrices' first rows."""
        plan = self.plan()
        if type(plan) is not dict:
            return plan.start()
        footsteps = plan["footsteps"]
        return plan["cop"][0], footsteps[0] if len(footsteps) else None

    def plan(self) -> dict[str, np.ndarray]:
        """The solution in the world frame (:meth:`.walking_mpc.WalkingStep.plan`): CoP and
        CoM at each interval's end, footsteps, rows [x, y] (evaluated once, for the advance,
        the monitor and the log)."""
        made = self._plan
        if made is None:
            made = self._plan = self.program_step.plan(self.solution.chi)
        return made


class WalkingModel:
    """WPG v.04: the CoP of each interval is the control (1.17)-(1.27)."""

    def __init__(self, config: WalkingConfig, initial: WalkingState, references: Callable[[float], WalkReferences]) -> None:
        if initial.stance is not config.timing.first_stance:
            raise ValueError(f"the initial stance {initial.stance.value} is not the gait's first stance "
                             f"{config.timing.first_stance.value}")
        self.config = config
        self.state = initial
        self.references = references
        self.fsm = StanceFSM(config.timing)
        self.t_ms = 0
        self.k = 0
        self.cop = cop_row(omega(initial.com_height, config.gravity)) @ initial.cstate  # z = c - c̈/ω² (1.11)
        self.support: Support | None = None
        self._swing: tuple[tuple, str, list, list] | None = None  # (stance key, side, position, velocity)
        self._previews = preview_cache(config.feet, config.timing, config.yaw_increment, config.N, config.T_ms, config.Ttds_ms)

    @property
    def t(self) -> float:
        return self.t_ms / 1000

    # -- the loop's interface ------------------------------------------------------------
    def form(self) -> WalkingStep | None:
        """The preview and condensed model of this control step; ``None`` when the walk is over."""
        st = self.state
        if not all(map(math.isfinite, st.cstate.tolist())):  # (6 floats: cheaper than np.isfinite(...).all())
            raise NonFiniteData(f"step {self.k} (t = {self.t:g} s): the CoM state is not finite")
        preview = self._previews(self.fsm, st.feet["left"].yaw, st.feet["right"].yaw, self.references(self.t))
        return None if preview is None else self._condense(preview)

    def record(self, step: WalkingStep, solution: Solution) -> StepRecord:
        if step.spec_record is not None:  # solved in the DCM (.dcm): recorded in the spec's variables
            return step.spec_record(self, solution)
        return self.new_record(StepRecord, step.preview, solution, step)

    def new_record(self, kind: type[StepRecord], preview: PreviewHorizon, solution: Solution | None,
                   step: WalkingStep | None) -> StepRecord:
        """A record of kind ``kind`` (:class:`StepRecord` or a subclass) of this control step:
        its time, state, CoP and the support now over ``preview`` (the CoP array is the
        model's until the advance replaces it, never written: shared)."""
        return kind(self.k, self.t, self.state, self.cop, self._support_now(preview), None, solution, step)

    def advance(self, record: StepRecord, command: dict | None = None, forcing: tuple[Forcing, ...] = ()) -> None:
        """Move by ``T_s`` under ``command`` (default: the record's, :meth:`command`) and the
        external ``forcing`` (:meth:`_advance_com`)."""
        cfg, st, fsm = self.config, self.state, self.fsm
        command = self.command(record) if command is None else command
        preview = record.preview
        # the swing foot during a single support (2.7), towards the planned landing
        if fsm.type in _SS:
            side = "right" if fsm.type is StanceType.LSS else "left"
            key = (fsm.steps_left, fsm.type)
            if self._swing is None or self._swing[0] != key:
                self._swing = (key, side, st.feet[side].position.tolist(), (0.0, 0.0, 0.0))
            _, _, pos, vel = self._swing
            landing = self._landing(preview, command["footstep"], side == "left")
            ground = st.feet["left" if side == "right" else "right"].position.item(2)
            now, pos, vel = swing_step(pos, vel, landing, fsm.time_ms / 1000, fsm.duration_ms / 1000,
                                       cfg.step_height, ground, cfg.Ts_ms / 1000)
            record.swing = (side, now)
            self._swing = (key, side, pos, vel)
        self.support = self._first_interval_support(preview)
        previous = fsm.type
        fsm.shift_time(cfg.Ts_ms)
        cstate = self._advance_com(record, command)
        for f in forcing:
            cstate = cstate + f.effect(self._force_response, cfg.Ts_ms / 1000).ravel()
        feet = st.feet  # (the states share their feet until one lands)
        if fsm.type is StanceType.TDS and fsm.tds_started and previous in _SS:
            landing_left = previous is StanceType.RSS
            side, support = ("left", "right") if landing_left else ("right", "left")
            s = preview.step_state(0)
            xy = self._landing(preview, command["footstep"], landing_left)
            feet = {**feet, side: Foot(np.array([xy[0], xy[1], feet[support].position[2]]), s.yaw)}
            self._swing = None
        self.state = WalkingState(cstate, st.com_height, feet, fsm.type, fsm.next_stance())
        self.cop = command["cop"].copy()
        self.t_ms += cfg.Ts_ms
        self.k += 1

    # -- disturbances (humoto_cli.families.disturbances) -------------------------------------------
    #: the measured state's components: CoM position, velocity and acceleration [x, y] (world)
    MEASURED = ("com_position", "com_velocity", "com_acceleration")
    #: the disturbances it takes
    DISTURBANCES = frozenset({"push", "force", "noise", "delay"})

    @property
    def omega(self) -> float:
        """``ω = sqrt(g / c^z)`` of this model's CoM height (1/s)."""
        return omega(self.state.com_height, self.config.gravity)

    def command(self, record: StepRecord) -> dict:
        """What the robot applies from a step's plan: the CoP at the end of the first interval
        and the first variable footstep (world; ``None`` when the horizon has none)."""
        cop, footstep = record.plan_start()
        return {"cop": cop, "footstep": footstep}

    def measured(self) -> dict[str, np.ndarray]:
        c = self.state.cstate
        return {name: c[[i, 3 + i]].copy() for i, name in enumerate(self.MEASURED)}

    def observe(self, measured: dict[str, np.ndarray]) -> None:
        """Form the next step from ``measured`` (the components of :meth:`measured`)."""
        c = np.empty(6)
        for i, name in enumerate(self.MEASURED):
            c[[i, 3 + i]] = measured[name]
        self.state = replace(self.state, cstate=c)

    def push(self, velocity: np.ndarray) -> None:
        """The CoM velocity jumps by ``velocity`` [x, y] (m/s); position and CoP do not."""
        c = self.state.cstate.copy()
        c[[1, 4]] += velocity
        self.state = replace(self.state, cstate=c)

    def last(self) -> StepRecord:
        """The state after the last control step (no solution)."""
        support = self.support if self.support is not None else self._initial_support()
        return StepRecord(self.k, self.t, self.state, self.cop.copy(), Support(self.fsm.type, support.position, support.yaw,
                                                                              support.lower, support.upper), None, None, None)

    # -- what WPG v.03 changes -------------------------------------------------------------
    def _condense(self, preview: PreviewHorizon) -> WalkingStep:
        st = self.state
        return form_step(preview, st.cstate, st.com_height, st.support_position(), self.config.gravity)

    def _advance_com(self, record: StepRecord, command: dict) -> np.ndarray:
        """The CoM state after ``T_s`` under the commanded CoP of the first interval (1.19);
        an external force adds :meth:`_force_response`."""
        model = _transition(self.config.Ts_ms / 1000, self.omega, record.preview.intervals[0].T)
        return model.A @ self.state.cstate + model.B @ command["cop"]

    def _force_response(self, tau: float) -> np.ndarray:
        """One axis's response to a unit extra acceleration (:func:`~.point_mass.force_response`)."""
        return force_response(tau, self.omega)

    # -- helpers ---------------------------------------------------------------------------
    def _support_now(self, preview: PreviewHorizon) -> Support:
        """The support of the CoP at t: the one of the previous step's first interval (its
        end is now), at the first step the current one."""
        if self.support is None:
            self.support = self._first_interval_support(preview)
        s = self.support
        return s if s.phase is self.fsm.type else Support(self.fsm.type, s.position, s.yaw, s.lower, s.upper)

    def _first_interval_support(self, preview: PreviewHorizon) -> Support:
        s0 = preview.interval_state(0)
        lo, hi = s0.cop_bounds
        return Support(s0.type, self.state.support_position(), s0.yaw, lo, hi)

    def _initial_support(self) -> Support:
        """A run that ends before its first step: the support of the first preview."""
        cfg, st = self.config, self.state
        preview = preview_horizon(StanceFSM(cfg.timing), cfg.feet, st.feet["left"].yaw, st.feet["right"].yaw,
                                  self.references(self.t), cfg.yaw_increment, 1, cfg.T_ms, cfg.Ttds_ms)
        if preview is None:
            z = np.zeros(2)
            return Support(self.fsm.type, st.support_position(), 0.0, z, z)
        return self._first_interval_support(preview)

    def _landing(self, preview: PreviewHorizon, first_step: np.ndarray, left: bool) -> np.ndarray:
        """Where a foot lands: the first variable footstep, or for the final aligned double
        support (whose variable "footstep" is its centre) the foot's place in it."""
        s = preview.step_state(0)
        if s.type is StanceType.DS:
            return self.config.feet.foot_from_ads(left, s.yaw, first_step)
        return first_step


class WrenchWalkingModel(WalkingModel):
    """WPG v.03: the CoM jerk is the control and an external wrench acts on the CoM (3.1)-(3.31):
    measured from the environment, predicted over the horizon, or decided by the QP (the leader)."""

    def __init__(self, config: WalkingConfig, initial: WalkingState, references: Callable[[float], WalkReferences]) -> None:
        super().__init__(config, initial, references)
        self._wrench = WrenchTracker(config.environment, config.prediction, config.object_offset, config.Ts_ms / 1000)
        self.path = initial.cstate[[0, 3]].copy()  # the reference path (world): the leader's trajectory
        self._partner = np.zeros(6)

    def _condense(self, preview: PreviewHorizon) -> WalkingStep:
        cfg, st = self.config, self.state
        self._partner = self._wrench.partner(self.t, st.cstate)
        forecast = self._wrench.forecast(preview, st.cstate, self._partner)
        return wrench_step(preview, st.cstate, st.com_height, st.support_position(), cfg.mass, forecast,
                           cfg.wrench == "decision", self.path, cfg.gravity)

    def record(self, step: WalkingStep, solution: Solution) -> StepRecord:
        """The CoP now, from the state and the wrench acting now (3.8), with the leader's
        decision for the first interval."""
        record = super().record(step, solution)
        self._partner = self._wrench.partner(self.t, self.state.cstate)  # a plant that did not form the step
        w0 = solution.chi[step.n - step.variables["wrench"]:][:4] if "wrench" in step.variables else None
        record.wrench = self._wrench.acting(self._partner, w0)
        record.cop = self._cop(record.wrench)
        return record

    def advance(self, record: StepRecord, command: dict | None = None, forcing: tuple[Forcing, ...] = ()) -> None:
        self._wrench.remember(self._partner)
        self.path = self.path + self.config.Ts_ms / 1000 * record.preview.intervals[0].velocity
        super().advance(record, command, forcing)

    def last(self) -> StepRecord:
        record = super().last()
        record.wrench = self._wrench.acting(self._wrench.partner(self.t, self.state.cstate), None)
        record.cop = self._cop(record.wrench)
        return record

    def _cop(self, wrench: np.ndarray) -> np.ndarray:
        st, cfg = self.state, self.config
        return cop_of_state(st.cstate, wrench, cfg.mass, st.com_height, cfg.gravity)

    def command(self, record: StepRecord) -> dict:
        """WPG v.03 applies the CoM jerk of the first interval (the CoP follows, 3.8)."""
        return {**super().command(record), "jerk": record.solution.chi[:2]}

    def _advance_com(self, record: StepRecord, command: dict) -> np.ndarray:
        """The CoM state after ``T_s`` under the commanded jerk of the first interval (3.14);
        an external force adds :meth:`_force_response`."""
        return jerk_advance(self.state.cstate, command["jerk"], self.config.Ts_ms / 1000)

    def _force_response(self, tau: float) -> np.ndarray:
        """The jerk-integrated CoM under a unit extra acceleration (:func:`acceleration_response`)."""
        return acceleration_response(tau)


def make_model(config: WalkingConfig, control: str, initial: WalkingState,
               references: Callable[[float], WalkReferences]) -> WalkingModel:
    """The model of ``model.control``: ``cop_position`` (WPG v.04) or ``com_jerk`` (WPG v.03)."""
    if control != "com_jerk" and config.parametrisation != "cop":
        from .dcm import dcm_model  # (imports this module)
        return dcm_model(config, initial, references)
    return (WrenchWalkingModel if control == "com_jerk" else WalkingModel)(config, initial, references)
