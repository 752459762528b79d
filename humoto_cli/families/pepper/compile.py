"""Compiling a Pepper scenario (``kind: scenario`` with a ``motion``), its controller
(``kind: mpc``, ``model.type: two_point_mass``) and robot (``kind: robot`` with ``base``,
``body`` and ``wheels``).  Loading and overrides:
:mod:`humoto_cli.spec.documents`."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from ...errors import SpecError
from ...families.base import Scenario
from ...spec.documents import Documents
from ...spec.mpc import horizon_error, milliseconds
from ...spec.program import Catalog, SolverSettings, check_task_rows, compile_program
from ...spec.validation import validate
from ...spec.yaml_loader import Document
from .model import PepperConfig, PepperModel, PepperState
from .motion_plan import MotionPlan, Segment
from .spec import PepperInitialStateSpec, PepperMpcSpec, PepperScenarioSpec, WheeledRobotSpec
from .two_point_mass import EXPRESSIONS, REFERENCES, REGIONS, Limits, TwoPointMass
from .wheels import Wheel, wheel_matrix

CATALOG = Catalog(EXPRESSIONS, REGIONS, REFERENCES)


@dataclass
class PepperScenario(Scenario):
    config: PepperConfig | None = None
    initial: PepperState | None = None
    plan: MotionPlan | None = None

    def model(self) -> PepperModel:
        return PepperModel(self.config, self.initial, self.plan)

    def mass(self) -> tuple[float | None, str]:
        """Forces and pushes act on the base's point mass."""
        return self.robot.base.mass, f"give the robot's base.mass (kg) in {self.files['robot.yaml']}"


def initial_state(spec: PepperInitialStateSpec) -> PepperState:
    state = lambda m: np.array([m.position, m.velocity, m.acceleration], dtype=float).T  # noqa: E731  (axis, derivative)
    return PepperState(state(spec.base), state(spec.body), float(spec.yaw))


def motion_plan(spec: PepperScenarioSpec, initial: PepperState) -> MotionPlan:
    arr = lambda v: None if v is None else np.array(v, dtype=float)  # noqa: E731
    segments = [Segment(s.duration, arr(s.velocity), arr(s.position), s.angular_velocity) for s in spec.motion]
    return MotionPlan(segments, initial.base[:, 0], initial.yaw)


def _config(c: PepperMpcSpec, cdoc: Document, robot: WheeledRobotSpec) -> PepperConfig:
    h = c.horizon
    T = milliseconds(h.T)
    Ts = milliseconds(h.T_s) if h.T_s is not None else T
    errs = []
    if T % Ts:
        errs.append(cdoc.error(("horizon", "T_s"), f"T = {h.T} s is not a multiple of T_s = {Ts / 1000} s", prefer_key=False))
    budget = horizon_error(cdoc, h.N, 12, 4)  # base and body states of both axes; four controls per interval
    if budget is not None:
        errs.append(budget)
    if errs:
        raise SpecError(errs)
    b, d = robot.base, robot.body
    return PepperConfig(
        model=TwoPointMass(b.mass, d.mass, b.com_height, d.com_height, robot.gravity),
        version=c.model.version, N=h.N, T_ms=T, Ts_ms=Ts,
        limits=Limits(b.support_radius / math.sqrt(2), b.max_velocity / math.sqrt(2), b.max_acceleration / math.sqrt(2),
                      np.array(d.offset_bounds.lower, dtype=float), np.array(d.offset_bounds.upper, dtype=float)),
        wheel_matrix=wheel_matrix([Wheel(tuple(w.position), w.yaw, w.radius) for w in robot.wheels]),
        max_wheel_velocity=robot.max_wheel_velocity)


def compile_scenario(family, docs: Documents) -> PepperScenario:
    """Validate, check and compile the documents of a Pepper scenario."""
    sdoc, cdoc, rdoc = docs.scenario, docs.controller, docs.robot
    scenario = validate(PepperScenarioSpec, sdoc)
    controller = validate(PepperMpcSpec, cdoc)
    robot = validate(WheeledRobotSpec, rdoc)
    program = compile_program(controller, cdoc, CATALOG)
    config = _config(controller, cdoc, robot)
    initial = initial_state(scenario.initial_state or robot.initial_state)
    files = docs.files()
    out = PepperScenario(
        name=scenario.name or files["scenario.yaml"].stem, family=family, program=program, solver=SolverSettings.of(controller.solver),
        files=files, documents=docs.as_dict(), spec=scenario, controller=controller, robot=robot, preview=scenario.output.preview,
        control_period=config.Ts_ms / 1000,
        metadata={"cop_half_side": repr(config.limits.cop_half_side), "max_wheel_velocity": repr(robot.max_wheel_velocity),
                  "wheel_positions": json.dumps([list(w.position) for w in robot.wheels])},
        config=config, initial=initial, plan=motion_plan(scenario, initial))
    _probe(out)
    return out


def _probe(s: PepperScenario) -> None:
    """Form the first control step once, so that size mismatches of targets and bounds are
    reported at their tasks before anything runs."""
    check_task_rows(s.program, s.model().form(), s.documents["controller"])
