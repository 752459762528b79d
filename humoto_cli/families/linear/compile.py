"""Compiling a linear scenario and its controller (``model.type: linear``): the checks a
pydantic model cannot make (matrix shapes against the signals' sizes, unknown or repeated
names, the horizon's periods, sizes of the initial state, the references and the regions),
each located at the offending value, then the discretised system, its condensed
predictions and the controller's task program."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from ...errors import Diagnostic, SpecError
from ...spec.documents import Documents
from ...spec.mpc import horizon_error, milliseconds, scheduled
from ...spec.program import Catalog, SolverSettings, check_task_rows, compile_program
from ...spec.validation import validate
from ...spec.yaml_loader import Document
from ..base import Family, Scenario
from .model import LinearModel, LinearPlant, predictions
from .spec import LinearMpcSpec, LinearScenarioSpec, ScheduledVector
from .system import KINDS, LinearSystem, Signal, signals, zoh


@dataclass
class LinearScenario(Scenario):
    plant: LinearPlant | None = None
    initial: np.ndarray | None = None  # x(0)

    def model(self) -> LinearModel:
        return LinearModel(self.plant, self.initial)


def _names(c: LinearMpcSpec, doc: Document, errs: list[Diagnostic]) -> None:
    """Signal names are one namespace; a signal's component names are distinct."""
    seen: dict[str, str] = {}
    for kind in KINDS:
        for name, value in getattr(c.model, kind).items():
            if name in seen:
                errs.append(doc.error(("model", kind, name), f"'{name}' is a name of the {seen[name]} already"))
            seen.setdefault(name, kind)
            if isinstance(value, list) and len(set(value)) != len(value):
                errs.append(doc.error(("model", kind, name), f"repeated component names in {value}", prefer_key=False))


def _matrix(doc: Document, key: str, value, rows: int, cols: int, what: str, errs: list[Diagnostic]) -> np.ndarray | None:
    """``value`` as a ``rows × cols`` array, or ``None`` with the error located."""
    path = ("model", key)
    if value is None:
        return None
    if len(value) != rows:
        errs.append(doc.error(path, f"{key} has {len(value)} rows, expected {rows} ({what})"))
        return None
    bad = [i for i, row in enumerate(value) if len(row) != cols]
    for i in bad:
        errs.append(doc.error(path + (i,), f"row {i} of {key} has {len(value[i])} values, expected {cols} ({what})", prefer_key=False))
    return None if bad else np.array(value, dtype=float)


def _system(c: LinearMpcSpec, doc: Document, T_ms: int, Ts_ms: int, errs: list[Diagnostic]) -> LinearSystem | None:
    m = c.model
    states, controls, outputs = (signals(getattr(m, kind)) for kind in KINDS)
    n, nu, p = (sum(s.size for s in sigs) for sigs in (states, controls, outputs))
    sizes = f"n = {n} states, m = {nu} controls, p = {p} outputs"
    continuous, discrete = (m.A_c, m.B_c), (m.A, m.B)
    if all(v is None for v in continuous + discrete):
        errs.append(doc.error(("model",), "the dynamics are missing: give A_c and B_c (continuous) or A and B (discrete)"))
        return None
    if any(v is not None for v in continuous) and any(v is not None for v in discrete):
        errs.append(doc.error(("model", "A" if m.A is not None else "B"), "give either A_c and B_c (continuous) or A and B (discrete), not both"))
        return None
    pair = ("A_c", "B_c") if any(v is not None for v in continuous) else ("A", "B")
    for key in pair:
        if getattr(m, key) is None:
            errs.append(doc.error(("model",), f"missing {key} (the dynamics need {' and '.join(pair)})"))
    if pair == ("A", "B") and Ts_ms != T_ms:
        errs.append(doc.error(("horizon", "T_s"), "discrete dynamics are given at T: the control period T_s must equal T "
                              "(give A_c and B_c to simulate at another period)", prefer_key=False))
    if outputs and m.C is None:
        errs.append(doc.error(("model", "outputs"), "outputs need C (y = C x + D u)"))
    for key in ("C", "D"):
        if not outputs and getattr(m, key) is not None:
            errs.append(doc.error(("model", key), f"{key} without outputs: name them in model.outputs"))
    A, B = (_matrix(doc, key, getattr(m, key), rows, cols, sizes, errs) for key, rows, cols in zip(pair, (n, n), (n, nu)))
    C = _matrix(doc, "C", m.C, p, n, sizes, errs) if outputs else np.zeros((0, n))
    D = _matrix(doc, "D", m.D, p, nu, sizes, errs) if outputs and m.D is not None else np.zeros((p, nu))
    if any(v is None for v in (A, B, C, D)) or errs:
        return None
    if pair == ("A_c", "B_c"):
        (Ad, Bd), (As, Bs) = zoh(A, B, T_ms / 1000), zoh(A, B, Ts_ms / 1000)
    else:
        Ad, Bd, As, Bs = A, B, A, B
    return LinearSystem(states, controls, outputs, Ad, Bd, As, Bs, C, D)


def _vector(value, size: int) -> np.ndarray:
    return np.full(size, float(value)) if isinstance(value, (int, float)) else np.array(value, dtype=float)


def _initial_state(s: LinearScenarioSpec, doc: Document, states: tuple[Signal, ...], errs: list[Diagnostic]) -> np.ndarray:
    by_name = {sig.name: sig for sig in states}
    x0 = np.zeros(sum(sig.size for sig in states))
    for name, value in s.initial_state.items():
        sig = by_name.get(name)
        if sig is None:
            errs.append(doc.error(("initial_state", name), f"unknown state '{name}' (states: {', '.join(by_name)})"))
        elif isinstance(value, list) and len(value) != sig.size:
            errs.append(doc.error(("initial_state", name), f"expected {sig.size} values (the size of '{name}'), got {len(value)}", prefer_key=False))
        else:
            x0[sig.rows] = _vector(value, sig.size)
    return x0


def _references(s: LinearScenarioSpec, doc: Document, errs: list[Diagnostic]) -> dict:
    """Name -> the value at a time (a constant or a piece-wise constant schedule whose
    entries have one size and increasing times)."""
    out = {}
    for name, ref in s.references.items():
        path = ("references", name)
        if isinstance(ref, list) and isinstance(ref[0], ScheduledVector):
            size = len(ref[0].value)
            for i, entry in enumerate(ref):
                if len(entry.value) != size:
                    errs.append(doc.error(path + (i, "value"), f"expected {size} values (as the first entry), got {len(entry.value)}", prefer_key=False))
                if i and entry.at <= ref[i - 1].at:
                    errs.append(doc.error(path + (i, "at"), f"at = {entry.at:g} s does not follow {ref[i - 1].at:g} s", prefer_key=False))
            out[name] = lambda t, ref=ref: scheduled(ref, t)
        else:
            value = np.atleast_1d(np.array(ref, dtype=float))
            out[name] = lambda t, value=value: value
    return out


def _regions(c: LinearMpcSpec, doc: Document, N: int, errs: list[Diagnostic]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Name -> the box of one period tiled over the ``N`` intervals."""
    out = {}
    for name, r in c.regions.items():
        path = ("regions", name)
        sizes = {len(v) for v in (r.lower, r.upper) if isinstance(v, list)}
        if len(sizes) > 1:
            errs.append(doc.error(path, f"lower has {len(r.lower)} values, upper {len(r.upper)}"))
            continue
        w = sizes.pop() if sizes else 1
        lo, hi = _vector(r.lower, w), _vector(r.upper, w)
        for i in np.flatnonzero(lo > hi):
            errs.append(doc.error(path + ("lower",), f"lower {lo[i]:g} > upper {hi[i]:g} (component {i})", prefer_key=False))
        out[name] = (np.tile(lo, N), np.tile(hi, N))
    return out


def _catalog(system: LinearSystem, c: LinearMpcSpec, s: LinearScenarioSpec) -> Catalog:
    def describe(kind: str, sig: Signal, when: str) -> str:
        comps = f" ({', '.join(sig.components)})" if sig.components else ""
        return f"{kind} {sig.name}{comps}, {sig.size} rows per interval, {when}"

    exprs = {sig.name: describe("state", sig, "at the end of each interval") for sig in system.states}
    exprs |= {sig.name: describe("control", sig, "held over each interval") for sig in system.controls}
    exprs |= {sig.name: describe("output", sig, "at the end of each interval") for sig in system.outputs}
    return Catalog(exprs, {name: "a box per interval" for name in c.regions},
                   {name: "sampled at the end of each interval" for name in s.references})


def signal_metadata(system: LinearSystem) -> str:
    """``{"states": {name: [component, ...]}, ...}`` for the viewer's labels (unnamed
    components: empty lists)."""
    return json.dumps({kind: {sig.name: list(sig.components) for sig in getattr(system, kind)} for kind in KINDS})


def compile_scenario(family: Family, docs: Documents) -> Scenario:
    """Validate, check and compile the documents of a linear scenario (raises SpecError)."""
    sdoc, cdoc = docs.scenario, docs.controller
    scenario = validate(LinearScenarioSpec, sdoc)
    controller = validate(LinearMpcSpec, cdoc)
    errs: list[Diagnostic] = []
    if scenario.robot is not None:
        errs.append(sdoc.error(("robot",), "a linear model has no robot"))
    _names(controller, cdoc, errs)
    h = controller.horizon
    T_ms = milliseconds(h.T)
    Ts_ms = T_ms if h.T_s is None else milliseconds(h.T_s)
    if T_ms % Ts_ms:
        errs.append(cdoc.error(("horizon", "T_s"), f"T = {h.T} s is not a multiple of T_s = {Ts_ms / 1000} s", prefer_key=False))
    system = None if errs else _system(controller, cdoc, T_ms, Ts_ms, errs)
    if system is not None:
        budget = horizon_error(cdoc, h.N, system.n + system.m + system.p, system.m)  # every signal's rows, the controls
        if budget is not None:
            errs.append(budget)
    if system is None or errs:
        raise SpecError(errs)
    x0 = _initial_state(scenario, sdoc, system.states, errs)
    references = _references(scenario, sdoc, errs)
    regions = _regions(controller, cdoc, h.N, errs)
    if errs:
        raise SpecError(errs)
    program = compile_program(controller, cdoc, _catalog(system, controller, scenario))
    plant = LinearPlant(system, h.N, T_ms, Ts_ms, milliseconds(scenario.duration), predictions(system, h.N), regions, references)
    check_task_rows(program, plant.form(0, x0), cdoc)
    return LinearScenario(
        name=scenario.name or docs.files()["scenario.yaml"].stem, family=family, program=program,
        solver=SolverSettings.of(controller.solver), files=docs.files(), documents=docs.as_dict(),
        spec=scenario, controller=controller, control_period=Ts_ms / 1000, preview=scenario.output.preview,
        metadata={"signals": signal_metadata(system)}, plant=plant, initial=x0)
