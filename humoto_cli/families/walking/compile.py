"""Compiling a walking ``kind: scenario`` with its controller (``kind: mpc``, point-mass
model) and robot (``kind: robot`` with feet): configuration, initial state, references.
Loading and overrides: :mod:`humoto_cli.spec.documents`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from ...errors import Diagnostic, SpecError
from ...families.base import Scenario
from ...spec.documents import Documents
from ...spec.mpc import horizon_error, milliseconds, scheduled
from ...spec.program import Catalog, SolverSettings, check_task_rows, compile_program
from ...spec.validation import validate
from ...spec.yaml_loader import Document
from .catalog import EXPRESSIONS, REFERENCES, REGIONS, WRENCH_EXPRESSIONS, WRENCH_REFERENCES
from .feet import FootParameters
from .model import Foot, WalkingConfig, WalkingModel, WalkingState, make_model
from .preview_horizon import WalkReferences
from .spec import InitialStateSpec, MpcSpec, ReferencesSpec, RobotSpec, ScenarioSpec
from .stance_fsm import GaitTiming, StanceType
from .wrench import Environment, ForceSegment, yaw_rotation

CATALOG = Catalog(EXPRESSIONS, REGIONS, REFERENCES)
WRENCH_CATALOG = Catalog(WRENCH_EXPRESSIONS, REGIONS, WRENCH_REFERENCES)  # WPG v.03


@dataclass
class WalkingScenario(Scenario):
    config: WalkingConfig | None = None
    initial: WalkingState | None = None
    #: the CoM velocity references (m/s, each stance's frame) as a function of time (s): the
    #: scenario's schedules, or a function of the caller's (``dataclasses.replace``)
    references: Callable[[float], WalkReferences] | None = None

    def model(self) -> WalkingModel:
        return make_model(self.config, self.controller.model.control, self.initial, self.references)

    def mass(self) -> tuple[float | None, str]:
        return self.robot.mass, f"give the robot's 'mass' (kg) in {self.files['robot.yaml']}"


def scheduled_references(spec: ReferencesSpec) -> Callable[[float], WalkReferences]:
    """The references of a scenario's ``references`` (constants or schedules) at time ``t``
    (constants: the same object at every ``t``)."""
    def at(t: float) -> WalkReferences:
        v = scheduled(spec.com_velocity, t)
        first = v if spec.first_stance_com_velocity is None else scheduled(spec.first_stance_com_velocity, t)
        return WalkReferences(v, first, scheduled(spec.last_stance_com_velocity, t))

    if not any(_is_schedule(r) for r in (spec.com_velocity, spec.first_stance_com_velocity, spec.last_stance_com_velocity)):
        constant = at(0.0)
        return lambda t: constant
    return at


def _is_schedule(reference) -> bool:
    """Whether a reference is a schedule ``[{at, value}, ...]`` (not ``None`` nor a constant)."""
    return bool(reference) and not isinstance(reference[0], (int, float))


def compile_scenario(family, docs: Documents) -> WalkingScenario:
    """Validate, check and compile the documents of a walking scenario."""
    sdoc, cdoc, rdoc = docs.scenario, docs.controller, docs.robot
    scenario = validate(ScenarioSpec, sdoc)
    controller = validate(MpcSpec, cdoc)
    robot = validate(RobotSpec, rdoc)
    jerk = controller.model.control == "com_jerk"
    program = compile_program(controller, cdoc, WRENCH_CATALOG if jerk else CATALOG)
    initial_spec = scenario.initial_state or robot.initial_state
    config = _config(controller, cdoc, robot)
    if jerk:
        if robot.mass is None:
            raise SpecError([rdoc.error(("name",), "a com_jerk controller (WPG v.03) needs the robot's 'mass' (kg)")])
        config = replace(config, environment=environment(scenario, controller.model.gravity))
    elif scenario.external_wrench is not None:
        raise SpecError([sdoc.error(("external_wrench",), "an external wrench needs a controller with model.control: com_jerk (WPG v.03)")])
    initial = initial_state(initial_spec)
    if initial.stance is not config.timing.first_stance:
        where = (sdoc, ("initial_state", "stance")) if scenario.initial_state else (rdoc, ("initial_state", "stance"))
        raise SpecError([where[0].error(where[1], f"the initial stance '{initial.stance.value}' differs from the gait's "
                                        f"first stance '{config.timing.first_stance.value}'", prefer_key=False)])
    files = docs.files()
    duration = scenario.duration
    out = WalkingScenario(
        name=scenario.name or files["scenario.yaml"].stem, family=family, program=program, solver=SolverSettings.of(controller.solver),
        files=files, documents=docs.as_dict(), spec=scenario, controller=controller, robot=robot,
        max_steps=None if duration == "until_plan_ends" else int(round(duration * 1000)) // config.Ts_ms,
        control_period=config.Ts_ms / 1000,
        preview=scenario.output.preview,
        metadata={"foot_size": json.dumps([robot.feet.foot_length, robot.feet.foot_width])},
        config=config, initial=initial, references=scheduled_references(scenario.references))
    _probe(out)
    return out


def environment(scenario: ScenarioSpec, gravity: float) -> Environment:
    """What acts on the robot besides its feet (see :class:`Environment`)."""
    w = scenario.external_wrench
    if w is None:
        return Environment(gravity=gravity)
    obj, partner = w.object, w.partner
    arr = lambda v: np.array(v, dtype=float)  # noqa: E731
    kw = {}
    if obj is not None:
        kw.update(object_mass=obj.mass, object_offset=arr(obj.offset))
    if partner is not None:
        kw.update(profile=tuple(ForceSegment(s.at, arr(s.force + s.torque), arr(s.force_rate + s.torque_rate)) for s in partner.profile),
                  sensor_rotation=yaw_rotation(partner.frame.yaw), sensor_position=arr(partner.frame.position),
                  damping=partner.damping)
    return Environment(gravity=gravity, **kw)


def initial_state(spec: InitialStateSpec) -> WalkingState:
    p, v, a = spec.com.position, spec.com.velocity, spec.com.acceleration
    cstate = np.array([p[0], v[0], a[0], p[1], v[1], a[1]], dtype=float)
    feet = {side: Foot(np.array(getattr(spec.feet, side).position, dtype=float), float(getattr(spec.feet, side).yaw))
            for side in ("left", "right")}
    return WalkingState(cstate, float(p[2]), feet, StanceType(spec.stance))


def _config(c: MpcSpec, doc: Document, robot: RobotSpec) -> WalkingConfig:
    errs: list[Diagnostic] = []
    h, g = c.horizon, c.gait
    T = milliseconds(h.T)
    Ts = milliseconds(h.T_s) if h.T_s is not None else T
    Ttds = milliseconds(h.T_tds) if h.T_tds is not None else T
    tds = milliseconds(g.transitional_double_support)
    if T % Ts:
        errs.append(doc.error(("horizon", "T_s"), f"T = {h.T} s is not a multiple of T_s = {Ts / 1000} s", prefer_key=False))
    if Ttds != tds:
        errs.append(doc.error(("horizon", "T_tds"), f"the TDS interval ({Ttds / 1000} s) must equal the TDS duration "
                              f"gait.transitional_double_support ({tds / 1000} s)"))
    for key in ("single_support", "first_stance_duration", "last_stance_duration"):
        if milliseconds(getattr(g, key)) % T:
            errs.append(doc.error(("gait", key), f"{getattr(g, key)} s is not a multiple of the sampling interval T = {T / 1000} s", prefer_key=False))
    if Ttds % Ts:
        errs.append(doc.error(("horizon", "T_tds"), f"the TDS interval ({Ttds / 1000} s) is not a multiple of T_s = {Ts / 1000} s"))
    ss = milliseconds(g.single_support)
    if g.steps and g.first_single_support != "none" and h.N * T < ss + Ttds:
        need = -(-(ss + Ttds) // T)
        errs.append(doc.error(("horizon", "N"), f"the horizon (N·T = {h.N * T / 1000:g} s) must cover a single support and "
                              f"the double support after it ({(ss + Ttds) / 1000:g} s), so that every landing is planned: "
                              f"N >= {need}", prefer_key=False))
    budget = horizon_error(doc, h.N, 6, 3)  # the CoM state [x ẋ ẍ y ẏ ÿ]; the CoP [x, y] and (at most) a footstep per interval
    if budget is not None:
        errs.append(budget)
    if errs:
        raise SpecError(errs)
    f = robot.feet
    timing = GaitTiming(
        ss_ms=milliseconds(g.single_support), tds_ms=tds, first_stance_ms=milliseconds(g.first_stance_duration),
        last_stance_ms=milliseconds(g.last_stance_duration), num_steps=g.steps,
        first_stance=StanceType(g.first_stance),
        first_ss=None if g.first_single_support == "none" else StanceType(g.first_single_support))
    return WalkingConfig(
        feet=FootParameters(f.max_step_length, f.min_feet_distance, f.max_feet_distance, f.default_feet_distance,
                            f.foot_length, f.foot_width),
        timing=timing, N=h.N, T_ms=T, Ts_ms=Ts, Ttds_ms=Ttds, yaw_increment=g.yaw_increment,
        step_height=g.step_height, gravity=c.model.gravity, mass=robot.mass, wrench=c.model.wrench,
        prediction=c.model.prediction, object_offset=c.model.object_offset, parametrisation=c.model.parametrisation)


def _probe(s: WalkingScenario) -> None:
    """Form the first control step once, so that size mismatches of targets, bounds and
    regions are reported at their tasks before anything runs."""
    doc = s.documents["controller"]
    step = s.model().form()
    if step is None:
        raise SpecError([doc.error(("gait",), "the plan is shorter than one horizon: nothing to simulate")])
    check_task_rows(s.program, step, doc)
