"""Compiling a Pepper scenario (``kind: scenario`` with a ``motion``), its controller
(``kind: mpc``, ``model.type: two_point_mass``) and robot (``kind: robot`` with ``base``,
``body`` and ``wheels``) into a simulation.  Loading and overrides:
:mod:`humoto_cli.spec.documents`."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import SpecError
from ..log import foxglove_scene, pepper_messages
from ..models.two_point_mass import EXPRESSIONS, REFERENCES, REGIONS, Limits, TwoPointMass
from ..modules.motion_plan import MotionPlan, Segment
from ..modules.wheels import Wheel, wheel_matrix
from ..sim.pepper import PepperConfig, PepperSimulation, PepperState
from ..sim.program import SolverSettings
from .documents import Catalog, Documents, check_task_rows, compile_program
from .pepper import PepperInitialStateSpec, PepperMpcSpec, PepperScenarioSpec, WheeledRobotSpec
from .validation import validate
from .walking import milliseconds
from .yaml_loader import Document

CATALOG = Catalog(EXPRESSIONS, REGIONS, REFERENCES)


@dataclass
class PepperScenario:
    spec: PepperScenarioSpec
    controller: PepperMpcSpec
    robot: WheeledRobotSpec
    config: PepperConfig
    initial: PepperState
    plan: MotionPlan
    documents: dict[str, Document]
    files: dict[str, Path]

    messages = pepper_messages  # the log's channels and messages
    family = "pepper"

    def foxglove_scene(self, state: dict, preview: dict | None):
        return foxglove_scene.pepper_scene(state, preview, self.config.limits.cop_half_side)

    def view_metadata(self) -> dict[str, str]:
        """What the viewer draws that the messages do not carry."""
        return {"cop_half_side": repr(self.config.limits.cop_half_side), "max_wheel_velocity": repr(self.robot.max_wheel_velocity),
                "wheel_positions": json.dumps([list(w.position) for w in self.robot.wheels])}

    @property
    def name(self) -> str:
        return self.spec.name or self.files["scenario.yaml"].stem

    def simulation(self) -> PepperSimulation:
        return PepperSimulation(self.config, self.initial, self.plan)

    def max_steps(self) -> int | None:
        return None  # the motion's duration ends the run


def initial_state(spec: PepperInitialStateSpec) -> PepperState:
    state = lambda m: np.array([m.position, m.velocity, m.acceleration], dtype=float).T  # noqa: E731  (axis, derivative)
    return PepperState(state(spec.base), state(spec.body), float(spec.yaw))


def motion_plan(spec: PepperScenarioSpec, initial: PepperState) -> MotionPlan:
    arr = lambda v: None if v is None else np.array(v, dtype=float)  # noqa: E731
    segments = [Segment(s.duration, arr(s.velocity), arr(s.position), s.angular_velocity) for s in spec.motion]
    return MotionPlan(segments, initial.base[:, 0], initial.yaw)


def _config(c: PepperMpcSpec, cdoc: Document, robot: WheeledRobotSpec, program) -> PepperConfig:
    h = c.horizon
    T = milliseconds(h.T)
    Ts = milliseconds(h.T_s) if h.T_s is not None else T
    errs = []
    if T % Ts:
        errs.append(cdoc.error(("horizon", "T_s"), f"T = {h.T} s is not a multiple of T_s = {Ts / 1000} s", prefer_key=False))
    if errs:
        raise SpecError(errs)
    b, d = robot.base, robot.body
    return PepperConfig(
        model=TwoPointMass(b.mass, d.mass, b.com_height, d.com_height, robot.gravity),
        version=c.model.version, N=h.N, T_ms=T, Ts_ms=Ts,
        limits=Limits(b.support_radius / math.sqrt(2), b.max_velocity / math.sqrt(2), b.max_acceleration / math.sqrt(2),
                      np.array(d.offset_bounds.lower, dtype=float), np.array(d.offset_bounds.upper, dtype=float)),
        wheel_matrix=wheel_matrix([Wheel(tuple(w.position), w.yaw, w.radius) for w in robot.wheels]),
        max_wheel_velocity=robot.max_wheel_velocity, program=program, solver=SolverSettings.of(c.solver))


def compile_scenario(docs: Documents) -> PepperScenario:
    """Validate, check and compile the documents of a Pepper scenario."""
    sdoc, cdoc, rdoc = docs.scenario, docs.controller, docs.robot
    scenario = validate(PepperScenarioSpec, sdoc)
    controller = validate(PepperMpcSpec, cdoc)
    robot = validate(WheeledRobotSpec, rdoc)
    program = compile_program(controller, cdoc, CATALOG)
    config = _config(controller, cdoc, robot, program)
    initial = initial_state(scenario.initial_state or robot.initial_state)
    out = PepperScenario(scenario, controller, robot, config, initial, motion_plan(scenario, initial),
                         docs.as_dict(), docs.files())
    _probe(out)
    return out


def _probe(s: PepperScenario) -> None:
    """Form the first control step once, so that size mismatches of targets and bounds are
    reported at their tasks before anything runs."""
    _, step = s.simulation().form()
    check_task_rows(s.config.program, step, s.documents["controller"])
