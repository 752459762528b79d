"""Loading a ``kind: scenario`` with its controller (``kind: mpc``) and robot (``kind: robot``)
and compiling them into a simulation: configuration, initial state, references.

Overrides: the scenario's ``overrides`` apply to the controller document; ``--set`` keys
apply to the scenario, or with the prefix ``controller.`` / ``robot.`` to those documents.
Every error names the file, line and column where the offending value stands (a scenario
override's error points at the override).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import Diagnostic, SpecError
from ..modules.feet import FootParameters
from ..modules.preview_horizon import WalkReferences
from ..modules.stance_fsm import GaitTiming, StanceFSM, StanceType
from ..paths import resolve_spec
from ..sim.walking import Foot, WalkingConfig, WalkingState, form
from ..sim.walking_program import EXPRESSIONS, REFERENCES, REGIONS, TaskProgram, WalkingProgram
from .expressions import ExpressionError, Node, names, parse
from .overrides import parse_override, set_value
from .problem import check_hierarchy
from .validation import validate
from .walking import InitialStateSpec, MpcSpec, RobotSpec, ScenarioSpec, milliseconds
from .yaml_loader import Document, Mark, format_path, load_file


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


def _kind(doc: Document, kind: str) -> None:
    if not isinstance(doc.data, dict):
        raise SpecError([doc.error((), f"expected a mapping with 'kind: {kind}'")])
    if doc.data.get("kind") != kind:
        raise SpecError([doc.error(("kind",), f"expected kind: {kind}, got {doc.data.get('kind')!r}", prefer_key=False)])


def _referenced(doc: Document, path: tuple, name: str, shipped: bool) -> Path:
    base = Path(doc.source).parent
    p = base / name
    if p.is_file():
        return p
    if shipped:
        found = resolve_spec(name)
        if found is not None:
            return found
    raise SpecError([doc.error(path, f"no such file: {name} (relative to {base})", prefer_key=False)])


def load_scenario(source: str | Path, overrides: list[str] | None = None) -> Scenario:
    """Load, override, validate, check and compile a scenario (raises :class:`SpecError`)."""
    per_doc: dict[str, list[tuple[str, object, Mark]]] = {"scenario": [], "controller": [], "robot": []}
    for text in overrides or []:
        key, value, here = parse_override(text)
        head, _, rest = key.partition(".")
        target = head if head in ("controller", "robot") and rest else "scenario"
        per_doc[target].append((rest if target != "scenario" else key, value, here))
    sdoc = load_file(source)
    _kind(sdoc, "scenario")
    for override in per_doc["scenario"]:
        set_value(sdoc, *override)
    scenario = validate(ScenarioSpec, sdoc)
    chain: list[Path] = []
    cdoc = load_controller(_referenced(sdoc, ("controller",), scenario.controller, shipped=True), chain)
    for path, value in _leaves(sdoc.data.get("overrides") or {}, ("overrides",)):
        set_value(cdoc, ".".join(str(p) for p in path[1:]), value, sdoc.mark(path, prefer_key=False))
    for override in per_doc["controller"]:
        set_value(cdoc, *override)
    controller = validate(MpcSpec, cdoc)
    if scenario.robot is not None:
        rdoc = load_file(_referenced(sdoc, ("robot",), scenario.robot, shipped=False))
    else:
        rdoc = load_file(_referenced(cdoc, ("robot",), controller.robot, shipped=False))
    _kind(rdoc, "robot")
    for override in per_doc["robot"]:
        set_value(rdoc, *override)
    robot = validate(RobotSpec, rdoc)
    program = compile_program(controller, cdoc)
    initial_spec = scenario.initial_state or robot.initial_state
    config = _config(controller, cdoc, robot, program)
    initial = initial_state(initial_spec)
    errs = []
    if initial.stance is not config.timing.first_stance:
        where = (sdoc, ("initial_state", "stance")) if scenario.initial_state else (rdoc, ("initial_state", "stance"))
        errs.append(where[0].error(where[1], f"the initial stance '{initial.stance.value}' differs from the gait's "
                                   f"first stance '{config.timing.first_stance.value}'", prefer_key=False))
    if errs:
        raise SpecError(errs)
    files = {"scenario.yaml": Path(sdoc.source), "robot.yaml": Path(rdoc.source)}
    files.update({"controller" + ".extends" * i + ".yaml": p for i, p in enumerate(chain)})
    out = Scenario(scenario, controller, robot, config, initial, {"scenario": sdoc, "controller": cdoc, "robot": rdoc}, files)
    _probe(out)
    return out


def _leaves(node, path: tuple):
    """``(path, value)`` of every non-mapping value below ``node`` (``{gait: {steps: 2}}``
    and ``{gait.steps: 2}`` both set ``gait.steps`` only)."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _leaves(value, path + (key,))
    else:
        yield path, node


def load_controller(path: Path, chain: list[Path] | None = None) -> Document:
    """A ``kind: mpc`` document; with ``extends: base.yaml`` the base's document with this
    one's top-level keys replacing the base's, except ``tasks``, which are merged by name (a
    variant adds or replaces tasks).  Every value keeps the mark of the file it comes from.
    ``chain`` receives the files read, the variant first."""
    chain = [] if chain is None else chain
    doc = load_file(path)
    _kind(doc, "mpc")
    chain.append(Path(path))
    base_name = doc.data.get("extends")
    if base_name is None:
        return doc
    if not isinstance(base_name, str):
        raise SpecError([doc.error(("extends",), "expected a file name", prefer_key=False)])
    base_path = _referenced(doc, ("extends",), base_name, shipped=False)
    if base_path.resolve() in {p.resolve() for p in chain}:
        raise SpecError([doc.error(("extends",), "a controller extends itself", prefer_key=False)])
    base = load_controller(base_path, chain)
    data = dict(base.data)
    for key, value in doc.data.items():
        if key == "extends":
            continue
        if key == "tasks" and isinstance(value, dict) and isinstance(data.get("tasks"), dict):
            data["tasks"] = {**data["tasks"], **value}
        else:
            data[key] = value
    # base marks first, the variant's replace them; the robot stays relative to the base
    merged = Document(data, doc.source, {**base.key_marks, **doc.key_marks}, {**base.value_marks, **doc.value_marks})
    if "robot" not in doc.data and "robot" in base.data:
        data["robot"] = str((Path(base.source).parent / base.data["robot"]).resolve())
    return merged


def initial_state(spec: InitialStateSpec) -> WalkingState:
    p, v, a = spec.com.position, spec.com.velocity, spec.com.acceleration
    cstate = np.array([p[0], v[0], a[0], p[1], v[1], a[1]], dtype=float)
    feet = {side: Foot(np.array(getattr(spec.feet, side).position, dtype=float), float(getattr(spec.feet, side).yaw))
            for side in ("left", "right")}
    return WalkingState(cstate, float(p[2]), feet, StanceType(spec.stance))


def _config(c: MpcSpec, doc: Document, robot: RobotSpec, program: WalkingProgram) -> WalkingConfig:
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
        step_height=g.step_height, gravity=c.model.gravity, program=program, method=c.solver.method,
        backend=c.solver.backend, max_iterations=c.solver.max_iterations, time_limit=c.solver.time_limit,
        hot_start=c.solver.hot_start)


def _parse(doc: Document, path: tuple, text: str, errs: list[Diagnostic]) -> Node | None:
    try:
        return parse(text)
    except ExpressionError as exc:
        m = doc.mark(path, prefer_key=False)
        # the column inside a plain one-line value; quoted values shift by their quote
        errs.append(Diagnostic(Mark(m.source, m.line, m.column + exc.column - 1), format_path(path), str(exc)))
        return None


def compile_program(c: MpcSpec, doc: Document) -> WalkingProgram:
    errs: list[Diagnostic] = []
    definitions: dict[str, Node] = {}
    for name, text in c.expressions.items():
        path = ("expressions", name)
        if name in EXPRESSIONS:
            errs.append(doc.error(path, f"'{name}' is an expression of the model already"))
            continue
        node = _parse(doc, path, text, errs)
        if node is not None:
            definitions[name] = node
    known = set(EXPRESSIONS) | set(definitions)
    for name, node in definitions.items():
        for ref in names(node):
            if ref.name not in known:
                errs.append(doc.error(("expressions", name), f"unknown expression '{ref.name}' (known: {', '.join(sorted(known))})", prefer_key=False))
    _check_cycles(definitions, doc, errs)
    tasks: dict[str, TaskProgram] = {}
    for name, t in c.tasks.items():
        base = ("tasks", name)
        node = _parse(doc, base + ("expression",), t.expression, errs)
        if node is None:
            continue
        bad = [r.name for r in names(node) if r.name not in known]
        if bad:
            errs.append(doc.error(base + ("expression",), f"unknown expression '{bad[0]}' (known: {', '.join(sorted(known))})", prefer_key=False))
            continue
        if t.within is not None:
            if t.within not in REGIONS:
                errs.append(doc.error(base + ("within",), f"unknown region '{t.within}' (regions: {', '.join(REGIONS)})", prefer_key=False))
                continue
            tasks[name] = TaskProgram(name, node, "within", t.gain, region=t.within)
        elif t.lower is not None or t.upper is not None:
            tasks[name] = TaskProgram(name, node, "bounds", t.gain, lower=t.lower, upper=t.upper)
        else:
            target, key = (t.equals, "equals") if t.equals is not None else (t.track, "track")
            if isinstance(target, str) and target not in REFERENCES:
                errs.append(doc.error(base + (key,), f"unknown reference '{target}' (references: {', '.join(REFERENCES)})", prefer_key=False))
                continue
            tasks[name] = TaskProgram(name, node, "target", t.gain, target=target)
    check_hierarchy(c, doc, errs)
    if errs:
        raise SpecError(errs)
    levels = [[(e.task, e.weight) for e in level] for level in c.hierarchy]
    used = {e for lv in levels for e, _ in lv}
    return WalkingProgram(definitions, {k: v for k, v in tasks.items() if k in used}, levels)


def _check_cycles(definitions: dict[str, Node], doc: Document, errs: list[Diagnostic]) -> None:
    state: dict[str, int] = {}

    def visit(name: str) -> bool:
        if state.get(name) == 1:
            return True
        if state.get(name) == 2 or name not in definitions:
            return False
        state[name] = 1
        cyclic = any(visit(r.name) for r in names(definitions[name]))
        state[name] = 2
        return cyclic

    for name in definitions:
        state.clear()
        if visit(name):
            errs.append(doc.error(("expressions", name), f"expression '{name}' refers to itself", prefer_key=False))


def _probe(s: Scenario) -> None:
    """Form the first control step once, so that size mismatches of targets, bounds and
    regions are reported at their tasks before anything runs."""
    cfg, doc = s.config, s.documents["controller"]
    formed = form(cfg, StanceFSM(cfg.timing), s.initial, s.references(0.0))
    if formed is None:
        raise SpecError([doc.error(("gait",), "the plan is shorter than one horizon: nothing to simulate")])
    _, step = formed
    lookup = cfg.program.expressions(step)
    errs = []
    for name, t in cfg.program.tasks.items():
        try:
            with np.errstate(all="ignore"):
                t.rows(step, lookup)
        except ValueError as exc:
            errs.append(doc.error(("tasks", name), str(exc)))
    if errs:
        raise SpecError(errs)
