"""Compiling a walking ``kind: scenario`` with its controller (``kind: mpc``, point-mass
model) and robot (``kind: robot`` with feet) into a simulation: configuration, initial
state, references.  Loading and overrides: :mod:`humoto_cli.spec.documents`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import Diagnostic, SpecError
from ..log import foxglove_scene, walking_messages
from ..modules.feet import FootParameters
from ..modules.preview_horizon import WalkReferences
from ..modules.stance_fsm import GaitTiming, StanceFSM, StanceType
from ..sim.program import Program, SolverSettings
from ..sim.walking import Foot, WalkingConfig, WalkingSimulation, WalkingState, form
from ..modules.wrench import Environment, ForceSegment, yaw_rotation
from ..sim.walking_program import EXPRESSIONS, REFERENCES, REGIONS, WRENCH_EXPRESSIONS, WRENCH_REFERENCES
from .documents import Catalog, Documents, check_task_rows, compile_program, load_documents
from .validation import validate
from .walking import InitialStateSpec, MpcSpec, RobotSpec, ScenarioSpec, milliseconds
from .yaml_loader import Document

CATALOG = Catalog(EXPRESSIONS, REGIONS, REFERENCES)
WRENCH_CATALOG = Catalog(WRENCH_EXPRESSIONS, REGIONS, WRENCH_REFERENCES)  # WPG v.03


@dataclass
class Scenario:
    spec: ScenarioSpec
    controller: MpcSpec
    robot: RobotSpec
    config: WalkingConfig
    initial: WalkingState
    documents: dict[str, Document]  # "scenario", "controller", "robot"
    files: dict[str, Path]  # every file read: scenario.yaml, controller.yaml (.extends.yaml ...), robot.yaml

    @property
    def name(self) -> str:
        return self.spec.name or self.files["scenario.yaml"].stem

    messages = walking_messages  # the log's channels and messages
    family = "walking"

    def foxglove_scene(self, state: dict, preview: dict | None):
        f = self.robot.feet
        return foxglove_scene.walking_scene(state, preview, (f.foot_length, f.foot_width))

    def view_metadata(self) -> dict[str, str]:
        """What the viewer draws that the messages do not carry."""
        return {"foot_size": json.dumps([self.robot.feet.foot_length, self.robot.feet.foot_width])}

    def simulation(self) -> WalkingSimulation:
        return WalkingSimulation(self.config, self.initial, self.references)

    def max_steps(self) -> int | None:
        if self.spec.duration == "until_plan_ends":
            return None
        return int(round(self.spec.duration * 1000)) // self.config.Ts_ms

    def references(self, t: float) -> WalkReferences:
        r = self.spec.references
        at = lambda ref: _scheduled(ref, t)  # noqa: E731
        v = at(r.com_velocity)
        return WalkReferences(v, v if r.first_stance_com_velocity is None else at(r.first_stance_com_velocity),
                              at(r.last_stance_com_velocity))


def _scheduled(ref, t: float) -> np.ndarray:
    if ref and not isinstance(ref[0], (int, float)):
        value = ref[0].value
        for entry in ref:
            if entry.at <= t + 1e-12:
                value = entry.value
        return np.array(value, dtype=float)
    return np.array(ref, dtype=float)


def load_scenario(source: str | Path, overrides: list[str] | None = None) -> Scenario:
    """Load, override, validate, check and compile a walking scenario (raises :class:`SpecError`)."""
    return compile_scenario(load_documents(source, overrides))


def compile_scenario(docs: Documents) -> Scenario:
    """Validate, check and compile the documents of a walking scenario."""
    sdoc, cdoc, rdoc = docs.scenario, docs.controller, docs.robot
    scenario = validate(ScenarioSpec, sdoc)
    controller = validate(MpcSpec, cdoc)
    robot = validate(RobotSpec, rdoc)
    jerk = controller.model.control == "com_jerk"
    program = compile_program(controller, cdoc, WRENCH_CATALOG if jerk else CATALOG)
    initial_spec = scenario.initial_state or robot.initial_state
    config = _config(controller, cdoc, robot, program)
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
    out = Scenario(scenario, controller, robot, config, initial, docs.as_dict(), docs.files())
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


def _config(c: MpcSpec, doc: Document, robot: RobotSpec, program: Program) -> WalkingConfig:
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
        step_height=g.step_height, gravity=c.model.gravity, program=program, solver=SolverSettings.of(c.solver),
        control=c.model.control, mass=robot.mass, wrench=c.model.wrench,
        prediction=c.model.prediction, object_offset=c.model.object_offset)


def _probe(s: Scenario) -> None:
    """Form the first control step once, so that size mismatches of targets, bounds and
    regions are reported at their tasks before anything runs."""
    cfg, doc = s.config, s.documents["controller"]
    formed = form(cfg, StanceFSM(cfg.timing), s.initial, s.references(0.0))
    if formed is None:
        raise SpecError([doc.error(("gait",), "the plan is shorter than one horizon: nothing to simulate")])
    check_task_rows(cfg.program, formed[1], doc)
