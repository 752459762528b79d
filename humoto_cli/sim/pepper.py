"""Closed-loop simulation of Pepper's MPC (manual Part III), as the original's loop runs it.

Every control period ``T_s``:

1. preview ``N`` intervals of the motion (:mod:`humoto_cli.modules.motion_plan`): headings,
   velocity and position references;
2. condense the model in the spec's version (:mod:`humoto_cli.models.two_point_mass`), form
   the spec's hierarchy and solve it, hot started from the previous solution and active set
   shifted by one interval;
3. advance base and body by ``T_s`` under the jerks of the first interval, and the heading
   by the commanded turn ``∫ ω dt`` over ``T_s``.

Every version is advanced by the same physical jerks, so their closed loops differ only by
what their numerics make of the same problem.  Frames: world (x forward at yaw 0, y left,
z up), metres, seconds, radians.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..core.hierarchy import ActiveSet, Hierarchy, Solution, Status
from ..models.two_point_mass import Horizon, Limits, PepperStep, TwoPointMass, advance, form_step
from ..modules.motion_plan import MotionPlan
from ..modules.wheels import saturated, wheel_speeds
from ..solvers import Solver
from .loop import run_steps
from .program import NonFiniteData, Program, SolverSettings, hot_start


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
    program: Program
    solver: SolverSettings = field(default_factory=SolverSettings)


@dataclass
class PepperRecord:
    """One control step: the state at ``t``, the motion commanded then and the solve."""

    step: int
    t: float
    state: PepperState
    body_height: float  # m, constant
    angular_velocity: float  # the commanded ω at t (rad/s)
    cop: np.ndarray  # the CoP at t (world) from the state: c_s + D_ps x_s + D_pd x_d
    wheels: np.ndarray  # wheel speeds at t (rad/s)
    wheels_saturated: np.ndarray
    solution: Solution
    hierarchy: Hierarchy
    horizon: Horizon
    program_step: PepperStep
    form_s: float
    step_s: float = 0.0
    _plan: dict | None = field(default=None, repr=False)

    def plan(self) -> dict[str, np.ndarray]:
        """The solution over the horizon (world): base, body and CoP at each interval's end."""
        if self._plan is None:
            chi, e = self.solution.chi, self.program_step.expressions
            self._plan = {name: e[name].value(chi).reshape(-1, 2) for name in ("base_position", "body_position", "cop")}
        return self._plan


def shift_solution(old: np.ndarray, variables: dict[str, int], N: int) -> np.ndarray:
    """The previous solution shifted by one interval: every variable block (``w`` values per
    interval) loses its first interval, zeros are appended."""
    out, start = np.zeros_like(old), 0
    for size in variables.values():
        w = size // N
        out[start:start + size - w] = old[start + w:start + size]
        start += size
    return out


class PepperSimulation:
    def __init__(self, config: PepperConfig, initial: PepperState, plan: MotionPlan) -> None:
        self.config = config
        self.state = initial
        self.plan = plan
        self.solver = Solver(config.solver.method, config.solver.backend)
        self.t_ms = 0
        self.k = 0
        self._old: tuple[np.ndarray, ActiveSet] | None = None

    def form(self) -> tuple[Horizon, PepperStep]:
        """The horizon and the condensed model of the current step."""
        cfg, st = self.config, self.state
        T = cfg.T_ms / 1000
        thetas, vel, pos, _ = self.plan.horizon(self.t_ms / 1000, st.yaw, cfg.N, T)
        horizon = Horizon(T, thetas, vel, pos)
        return horizon, form_step(cfg.version, cfg.model, horizon, st.base, st.body, cfg.limits)

    def step(self) -> PepperRecord | None:
        """Solve and advance one control period; ``None`` when the motion is over.  A record
        whose solution is not optimal leaves the state where it was."""
        cfg, st = self.config, self.state
        if self.t_ms >= round(self.plan.duration * 1000):
            return None
        t0 = time.perf_counter()
        if not (np.all(np.isfinite(st.base)) and np.all(np.isfinite(st.body))):
            raise NonFiniteData(f"step {self.k} (t = {self.t_ms / 1000:g} s): the state is not finite")
        t, Ts = self.t_ms / 1000, cfg.Ts_ms / 1000
        horizon, ps = self.form()
        omega = self.plan.at(t).angular_velocity
        try:
            hierarchy, groups = cfg.program.hierarchy(ps)
        except ValueError as exc:
            raise NonFiniteData(f"step {self.k} (t = {t:g} s): {exc}") from None
        guess = active = None
        if self._old is not None:
            chi_old, as_old = self._old
            guess, active = hot_start(cfg.solver.hot_start, lambda: shift_solution(chi_old, ps.variables, ps.N), as_old, groups, hierarchy)
        form_s = time.perf_counter() - t0
        sol = self.solver.solve(hierarchy, guess=guess, active_set_guess=active,
                                max_iterations=cfg.solver.max_iterations, time_limit=cfg.solver.time_limit)
        cop = st.base[:, 0] + cfg.model.cop_offset(st.base, st.body)
        wheels = wheel_speeds(cfg.wheel_matrix, st.yaw, st.base[:, 1], omega)
        record = PepperRecord(self.k, t, st, cfg.model.body_height, omega, cop, wheels,
                              saturated(wheels, cfg.max_wheel_velocity), sol, hierarchy, horizon, ps, form_s)
        if sol.status is Status.OPTIMAL:
            self._old = (sol.chi.copy(), sol.active_set)
            e = ps.expressions
            base_jerk, body_jerk = e["base_jerk"].value(sol.chi)[:2], e["body_jerk"].value(sol.chi)[:2]
            base, body = advance(st.base, st.body, base_jerk, body_jerk, Ts)
            self.state = PepperState(base, body, st.yaw + self.plan.turned(t, t + Ts))
            self.t_ms += cfg.Ts_ms
            self.k += 1
        record.step_s = time.perf_counter() - t0
        return record

    def run(self, max_steps: int | None = None,
            on_step: Callable[[PepperRecord], None] | None = None) -> tuple[list[PepperRecord], Status]:
        """Step until the run is over, ``max_steps`` or a failed solve (:func:`run_steps`)."""
        return run_steps(self.step, max_steps, on_step)
