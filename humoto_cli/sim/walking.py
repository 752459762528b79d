"""Closed-loop simulation of a walking controller (WPG v.04), as Humoto's wpg04 loop runs it.

Every control period ``T_s``:

1. preview the stances over ``N`` intervals (:mod:`humoto_cli.modules.preview_horizon`);
   when the final double support can no longer fill the horizon the run is over;
2. condense the model (:mod:`humoto_cli.models.walking_mpc`), form the spec's hierarchy and
   solve it, hot started from the shifted previous solution and active set;
3. advance the stance state machine by ``T_s`` and the CoM by ``T_s`` of the first interval
   under its planned CoP (1.19); at the start of a TDS the swinging foot lands where the
   plan put it; during a single support the swing foot follows the cubic of 2.7.

Frames: world (x forward, y left, z up), metres, yaw in rad, time in seconds (integer
milliseconds inside, as the state machine counts).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable

import numpy as np

from ..core.hierarchy import ActiveSet, Solution, Status
from ..models.point_mass import cop_position_model, cop_row, omega
from ..models.walking_mpc import WalkingStep, form_step
from ..models.wrench_walking_mpc import WrenchForecast, advance as jerk_advance, cop_of_state, form_step as wrench_step
from ..modules.feet import FootParameters
from ..modules.preview_horizon import PreviewHorizon, WalkReferences, preview_horizon
from ..modules.stance_fsm import GaitTiming, StanceFSM, StanceType
from ..modules.swing_foot import SwingState, swing_step
from ..modules.wrench import Environment
from ..solvers import Solver
from .loop import run_steps
from .program import NonFiniteData, Program, SolverSettings, hot_start
from .walking_program import shift_guess
from .wrench_forecast import WrenchTracker, wrenches

_SS = (StanceType.LSS, StanceType.RSS)


@lru_cache(maxsize=64)
def _transition(Ts: float, w: float, interval: float):
    """The CoM over ``Ts`` of an interval of length ``interval`` (1.19), cached per pattern."""
    return cop_position_model(Ts, w, interval=interval)


def form(cfg: WalkingConfig, fsm: StanceFSM, state: WalkingState, refs: WalkReferences,
         forecast: Callable[[PreviewHorizon], WrenchForecast] | None = None,
         path_start: np.ndarray | None = None) -> tuple[PreviewHorizon, WalkingStep] | None:
    """The preview horizon and the condensed model of one control step; ``None`` when the
    walk is over (the final double support cannot fill the horizon).  A ``com_jerk``
    controller (WPG v.03) takes the wrench ``forecast`` of the horizon (default: none) and the
    reference path's position now."""
    preview = preview_horizon(fsm, cfg.feet, state.feet["left"].yaw, state.feet["right"].yaw, refs,
                              cfg.yaw_increment, cfg.N, cfg.T_ms, cfg.Ttds_ms)
    if preview is None:
        return None
    if cfg.control == "com_jerk":
        N = len(preview.intervals)
        fc = forecast(preview) if forecast is not None else WrenchForecast(np.zeros(N), np.zeros((N, 4)))
        return preview, wrench_step(preview, state.cstate, state.com_height, state.support_position(), cfg.mass, fc,
                                    cfg.wrench == "decision", path_start, cfg.gravity)
    return preview, form_step(preview, state.cstate, state.com_height, state.support_position(), cfg.gravity)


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

    def support_position(self) -> np.ndarray:
        """The support foot (SS), midway between the feet (DS), the coming support (TDS)."""
        s = self.next_stance if self.stance is StanceType.TDS else self.stance
        if s is StanceType.LSS:
            return self.feet["left"].position[:2].copy()
        if s is StanceType.RSS:
            return self.feet["right"].position[:2].copy()
        return (self.feet["left"].position[:2] + self.feet["right"].position[:2]) / 2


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
    program: Program
    solver: SolverSettings = field(default_factory=SolverSettings)
    # WPG v.03 (control com_jerk): robot mass (kg), how the wrench enters, the environment
    control: str = "cop_position"  # | "com_jerk"
    mass: float | None = None
    wrench: str = "predicted"  # | "decision"
    prediction: str = "constant"  # | "linear"
    object_offset: str = "constant"  # | "predicted_com"
    environment: Environment = field(default_factory=Environment)


@dataclass(frozen=True)
class Support:
    """The support region holding the CoP at an instant: its frame and the CoP bounds in it."""

    phase: StanceType
    position: np.ndarray
    yaw: float
    lower: np.ndarray
    upper: np.ndarray


@dataclass
class StepRecord:
    """One control step: the state at ``t`` and what the controller decided from it."""

    step: int
    t: float
    state: WalkingState
    cop: np.ndarray  # the CoP at t (world), the end point of the previous interval's plan
    support: Support
    swing: tuple[str, SwingState] | None
    solution: Solution
    preview: PreviewHorizon
    program_step: WalkingStep
    form_s: float
    step_s: float = 0.0
    wrench: np.ndarray | None = None  # WPG v.03: the wrench acting at t (f, n) on the CoM, world
    _plan: dict | None = field(default=None, repr=False)

    def wrench_prediction(self) -> np.ndarray | None:
        """WPG v.03: the wrench of the plan at the end of each interval (N, 6)."""
        e = self.program_step.expressions
        if "wrench" not in e:
            return None
        planar = e["wrench"].value(self.solution.chi)
        fz = self.program_step.references["wrench_fz"]
        return wrenches(planar, fz)

    def feet(self) -> dict[str, Foot]:
        feet = dict(self.state.feet)
        if self.swing is not None:  # the swinging foot where the swing trajectory has it
            side, sw = self.swing
            feet[side] = Foot(sw.position, feet[side].yaw)
        return feet

    def plan(self) -> dict[str, np.ndarray]:
        """The solution in the world frame: CoP and CoM at each interval's end, footsteps."""
        if self._plan is None:
            chi, e = self.solution.chi, self.program_step.expressions
            self._plan = {"cop": e["cop"].value(chi).reshape(-1, 2), "footsteps": e["footsteps"].value(chi).reshape(-1, 2),
                          "com": e["com_position"].value(chi).reshape(-1, 2)}
        return self._plan


class WalkingSimulation:
    def __init__(self, config: WalkingConfig, initial: WalkingState,
                 references: Callable[[float], WalkReferences]) -> None:
        if initial.stance is not config.timing.first_stance:
            raise ValueError(f"the initial stance {initial.stance.value} is not the gait's first stance "
                             f"{config.timing.first_stance.value}")
        self.config = config
        self.state = initial
        self.references = references
        self.fsm = StanceFSM(config.timing)
        self.solver = Solver(config.solver.method, config.solver.backend)
        self.t_ms = 0
        self.k = 0
        self.cop = cop_row(omega(initial.com_height, config.gravity)) @ initial.cstate  # z = c - c̈/ω² (1.11)
        self.support: Support | None = None
        self._old: tuple[np.ndarray, int, ActiveSet] | None = None
        self._swing: tuple[tuple, str, np.ndarray, np.ndarray] | None = None
        self._wrench = WrenchTracker(config.environment, config.prediction, config.object_offset, config.Ts_ms / 1000)
        self.path = initial.cstate[[0, 3]].copy()  # the reference path (world): the leader's trajectory

    # -- one control step ----------------------------------------------------------------
    def step(self) -> StepRecord | None:
        """Solve and advance one control period; ``None`` when the walk is over.  A record
        whose solution is not optimal leaves the state where it was."""
        cfg, st = self.config, self.state
        t0 = time.perf_counter()
        if not np.all(np.isfinite(st.cstate)):
            raise NonFiniteData(f"step {self.k} (t = {self.t_ms / 1000:g} s): the CoM state is not finite")
        t = self.t_ms / 1000
        jerk = cfg.control == "com_jerk"
        partner = self._wrench.partner(t, st.cstate) if jerk else None
        formed = form(cfg, self.fsm, st, self.references(t),
                      (lambda preview: self._wrench.forecast(preview, st.cstate, partner)) if jerk else None, self.path)
        if formed is None:
            return None
        preview, ws = formed
        try:
            hierarchy, groups = cfg.program.hierarchy(ws)
        except ValueError as exc:  # a task with non-finite rows
            raise NonFiniteData(f"step {self.k} (t = {self.t_ms / 1000:g} s): {exc}") from None
        guess = active = None
        if self._old is not None:
            chi_old, M_old, as_old = self._old
            guess, active = hot_start(cfg.solver.hot_start, lambda: shift_guess(chi_old, ws.N, M_old, ws.M, ws.variables.get("wrench", 0) // ws.N),
                                      as_old, groups, hierarchy)
        form_s = time.perf_counter() - t0
        sol = self.solver.solve(hierarchy, guess=guess, active_set_guess=active,
                                max_iterations=cfg.solver.max_iterations, time_limit=cfg.solver.time_limit)
        here = self._support_now(preview)
        record = StepRecord(self.k, t, st, self.cop.copy(), here, None, sol, preview, ws, form_s)
        if jerk:  # the CoP now, from the state and the wrench acting now (3.8)
            w0 = sol.chi[ws.n - ws.variables["wrench"]:][:4] if "wrench" in ws.variables else None
            record.wrench = self._wrench.acting(partner, w0)
            record.cop = cop_of_state(st.cstate, record.wrench, cfg.mass, st.com_height, cfg.gravity)
        if sol.status is not Status.OPTIMAL:
            record.step_s = time.perf_counter() - t0
            return record
        self._old = (sol.chi.copy(), ws.M, sol.active_set)
        if jerk:
            self._wrench.remember(partner)
            self.path = self.path + cfg.Ts_ms / 1000 * preview.intervals[0].velocity
        self._advance(record)
        record.step_s = time.perf_counter() - t0
        return record

    def _support_now(self, preview: PreviewHorizon) -> Support:
        """The support of the CoP at t: the one of the previous step's first interval (its
        end is now), at the first step the current one."""
        if self.support is None:
            self.support = self._first_interval_support(preview)
        s = self.support
        return Support(self.fsm.type, s.position, s.yaw, s.lower, s.upper)

    def _first_interval_support(self, preview: PreviewHorizon) -> Support:
        s0 = preview.interval_state(0)
        lo, hi = s0.cop_bounds
        return Support(s0.type, self.state.support_position(), s0.yaw, lo, hi)

    def _advance(self, record: StepRecord) -> None:
        cfg, st, fsm = self.config, self.state, self.fsm
        plan = record.plan()
        # the swing foot during a single support (2.7), towards the planned landing
        if fsm.type in _SS:
            side = "right" if fsm.type is StanceType.LSS else "left"
            key = (fsm.steps_left, fsm.type)
            if self._swing is None or self._swing[0] != key:
                self._swing = (key, side, st.feet[side].position.copy(), np.zeros(3))
            _, _, pos, vel = self._swing
            landing = self._landing(record.preview, plan["footsteps"][0], side == "left")
            ground = st.feet["left" if side == "right" else "right"].position[2]
            now, pos, vel = swing_step(pos, vel, landing, fsm.time_ms / 1000, fsm.duration_ms / 1000,
                                       cfg.step_height, ground, cfg.Ts_ms / 1000)
            record.swing = (side, now)
            self._swing = (key, side, pos, vel)
        self.support = self._first_interval_support(record.preview)
        previous = fsm.type
        fsm.shift_time(cfg.Ts_ms)
        z1 = plan["cop"][0]
        if cfg.control == "com_jerk":  # the jerk of the first interval for T_s (3.14)
            cstate = jerk_advance(st.cstate, record.solution.chi[:2], cfg.Ts_ms / 1000)
        else:
            model = _transition(cfg.Ts_ms / 1000, record.program_step.omega, record.preview.intervals[0].T)
            cstate = model.A @ st.cstate + model.B @ z1
        feet = dict(st.feet)
        if fsm.type is StanceType.TDS and fsm.tds_started and previous in _SS:
            landing_left = previous is StanceType.RSS
            side, support = ("left", "right") if landing_left else ("right", "left")
            s = record.preview.step_state(0)
            xy = self._landing(record.preview, plan["footsteps"][0], landing_left)
            feet[side] = Foot(np.array([xy[0], xy[1], feet[support].position[2]]), s.yaw)
            self._swing = None
        self.state = WalkingState(cstate, st.com_height, feet, fsm.type, fsm.next_stance())
        self.cop = z1.copy()
        self.t_ms += cfg.Ts_ms
        self.k += 1

    def _landing(self, preview: PreviewHorizon, first_step: np.ndarray, left: bool) -> np.ndarray:
        """Where a foot lands: the first variable footstep, or for the final aligned double
        support (whose variable "footstep" is its centre) the foot's place in it."""
        s = preview.step_state(0)
        if s.type is StanceType.DS:
            return self.config.feet.foot_from_ads(left, s.yaw, first_step)
        return first_step

    def run(self, max_steps: int | None = None,
            on_step: Callable[[StepRecord], None] | None = None) -> tuple[list[StepRecord], Status]:
        """Step until the run is over, ``max_steps`` or a failed solve (:func:`run_steps`)."""
        return run_steps(self.step, max_steps, on_step)
