"""Disturbances and plant mismatch: the simulated robot (the plant) is not the controller's
model (spec: :mod:`humoto_cli.spec.disturbances`).

A scenario with ``disturbances`` or ``plant`` runs two models of its family: the controller's
(compiled from the documents) forms every step; the plant (compiled again with the ``plant``
overrides, else the same documents) is the robot that moves.  Both step through the same
control periods and gait: the ``plant`` keys change the robot (masses, heights, feet, the
initial state, a linear system's matrices), not the horizon's timing.  Every control period ``k``
(``t_k = k T_s``):

1. a ``push`` due at ``t_k`` changes the plant's CoM (Pepper: base) velocity by ``velocity``
   (m/s) or ``impulse / m`` (N·s / kg, the plant's mass), position and CoP unchanged;
2. the controller measures the plant's state (:meth:`~humoto_cli.families.base.Plant.measured`),
   plus ``noise``: ``N(0, std²)`` per component, drawn from ``numpy.random.default_rng(seed)``
   in the order of the family's ``MEASURED`` components, every step;
3. the controller forms and the loop solves; the record is the plant's true state;
4. the plant applies the command of the step ``k - delay`` (step 0's before it exists) over
   ``T_s``, with the part of each ``force`` that falls in ``[t_k, t_k + T_s]`` as an extra
   acceleration ``f / m`` (:class:`~humoto_cli.families.base.Forcing`: its exact response,
   per family); the controller's model advances its own bookkeeping (stance, feet, time)
   under the same command.

The record of step ``k`` carries ``disturbance``: the push (m/s) applied at ``t_k``, the
mean force over ``[t_k, t_k + T_s]`` (N), the noise drawn (per component) and the delay (control
periods), whichever act.  A zero push, a zero force and no noise reproduce the undisturbed run
exactly.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from ..errors import SpecError
from .base import Forcing, Plant, Record, Scenario

#: times closer than this are equal (s)
_EPS = 1e-9


@dataclass(frozen=True)
class Force:
    start: float  # s
    end: float  # s
    force: np.ndarray  # N, world [x, y]
    acceleration: np.ndarray  # f / m (m/s²)


@dataclass(frozen=True)
class Disturbances:
    """The compiled ``disturbances`` and ``plant`` of a scenario."""

    plant: Scenario  # the simulated robot (the controller's own scenario when no plant overrides)
    pushes: dict[int, np.ndarray]  # control step -> velocity change (m/s)
    forces: tuple[Force, ...]
    noise: dict[str, np.ndarray]  # measured component -> standard deviations (one per component's row)
    seed: int
    delay: int  # control periods
    control_period: float  # T_s (s)

    def model(self, controller: Scenario) -> DisturbedModel:
        """A fresh run: the controller's model of ``controller`` and the plant."""
        return DisturbedModel(controller.model(), self.plant.model(), self)

    def forcing(self, k: int) -> list[tuple[Force, Forcing]]:
        """The forces acting over the control period ``[t_k, t_k + T_s]`` and their part in it."""
        Ts = self.control_period
        t0 = k * Ts
        out = []
        for f in self.forces:
            s0, s1 = max(f.start - t0, 0.0), min(f.end - t0, Ts)
            if s1 - s0 > _EPS:
                out.append((f, Forcing(f.acceleration, s0, s1)))
        return out


class DisturbedModel:
    """The closed loop's model of a disturbed run (the :class:`~humoto_cli.families.base.Model`
    protocol): the controller's model forms, the plant moves and is recorded."""

    def __init__(self, controller: Plant, plant: Plant, d: Disturbances) -> None:
        self.controller, self.plant, self.d = controller, plant, d
        self.rng = np.random.default_rng(d.seed)
        self.commands: deque = deque()
        self.k = 0
        self.acting: dict | None = None

    @property
    def t(self) -> float:
        return self.plant.t

    def form(self):
        d, acting = self.d, {}
        push = d.pushes.get(self.k)
        if push is not None:
            self.plant.push(push)
            acting["push"] = push.tolist()
        measured = self.plant.measured()
        if d.noise:
            noise = {name: self.rng.normal(0.0, d.noise[name]) for name in self.plant.MEASURED if name in d.noise}
            measured = {name: v + noise[name] if name in noise else v for name, v in measured.items()}
            acting["noise"] = {name: v.tolist() for name, v in noise.items()}
        forcing = d.forcing(self.k)
        if forcing:
            acting["force"] = (sum(f.force * (g.end - g.start) for f, g in forcing) / d.control_period).tolist()
        if d.delay:
            acting["delay"] = d.delay
        self.acting = acting or None
        self.controller.observe(measured)
        return self.controller.form()

    def record(self, step, solution) -> Record:
        record = self.plant.record(step, solution)
        record.disturbance = self.acting
        return record

    def advance(self, record: Record) -> None:
        self.commands.append(self.plant.command(record))
        applied = self.commands.popleft() if len(self.commands) > self.d.delay else self.commands[0]
        self.controller.advance(record, applied)
        self.plant.advance(record, applied, tuple(g for _, g in self.d.forcing(self.k)))
        self.k += 1

    def last(self) -> Record:
        return self.plant.last()


def compile_disturbances(scenario: Scenario, plant: Scenario | None) -> Disturbances | None:
    """The disturbances of a compiled ``scenario`` with its ``plant`` (compiled with the
    spec's ``plant`` overrides, ``None`` without them); ``None`` when it has neither.
    Raises a located :class:`SpecError` for what the family or the robot cannot do."""
    spec, doc = scenario.spec, scenario.documents["scenario"]
    if not spec.disturbances and plant is None:
        return None
    if plant is not None and plant.control_period != scenario.control_period:
        raise SpecError([doc.error(("plant",), f"the plant runs at the controller's control period: T_s = "
                                   f"{plant.control_period:g} s in the plant, {scenario.control_period:g} s in the controller")])
    plant = scenario if plant is None else plant
    probe = plant.model()
    if not all(hasattr(probe, name) for name in ("DISTURBANCES", "MEASURED", "measured", "observe", "command")):
        raise SpecError([doc.error(("disturbances",) if spec.disturbances else ("plant",),
                                   f"the {scenario.family.name} family does not support disturbances or a plant")])
    sizes = {name: len(v) for name, v in probe.measured().items()}
    Ts = scenario.control_period
    mass, where = plant.mass()
    pushes: dict[int, np.ndarray] = {}
    forces, noise, seed, delay, errors = [], {}, 0, 0, []

    def per_mass(path: tuple, value: list[float]) -> np.ndarray:
        if mass is None:
            errors.append(doc.error(path, f"an impulse or a force is divided by the robot's mass: {where}"))
            return np.zeros(2)
        return np.asarray(value, dtype=float) / mass

    seen: set[str] = set()
    for i, entry in enumerate(spec.disturbances):
        kind = next(iter(type(entry).model_fields))
        path = ("disturbances", i, kind)
        if kind in ("noise", "delay") and kind in seen:
            errors.append(doc.error(path, f"at most one {kind} per scenario"))
        seen.add(kind)
        if kind not in probe.DISTURBANCES:
            errors.append(doc.error(path, f"the {scenario.family.name} family's model takes no {kind} (it takes: "
                                    f"{', '.join(sorted(probe.DISTURBANCES))})"))
        elif kind == "push":
            p = entry.push
            k = round(p.at / Ts)
            if abs(k * Ts - p.at) > _EPS:
                errors.append(doc.error(path + ("at",), f"a push acts at a control step: at = {p.at:g} s is not a "
                                        f"multiple of T_s = {Ts:g} s", prefer_key=False))
            dv = np.asarray(p.velocity, dtype=float) if p.velocity is not None else per_mass(path + ("impulse",), p.impulse)
            pushes[k] = pushes.get(k, np.zeros(2)) + dv
        elif kind == "force":
            f = entry.force
            force = np.asarray(f.force, dtype=float)
            forces.append(Force(f.start, f.start + f.duration, force, per_mass(path + ("force",), f.force)))
        elif kind == "noise":
            for name, std in entry.noise.std.items():
                std = np.atleast_1d(np.asarray(std, dtype=float))
                if name not in sizes:
                    errors.append(doc.error(path + ("std", name), f"no measured component {name!r} (the "
                                            f"{scenario.family.name} family measures {', '.join(probe.MEASURED)})"))
                elif len(std) not in (1, sizes[name]):
                    errors.append(doc.error(path + ("std", name), f"one standard deviation or {sizes[name]} (the size of "
                                            f"{name!r}), got {len(std)}", prefer_key=False))
                else:
                    noise[name] = np.broadcast_to(std, (sizes[name],)).copy()
            seed = entry.noise.seed
        else:
            delay = entry.delay.steps
    if errors:
        raise SpecError(errors)
    return Disturbances(plant, pushes, tuple(forces), noise, seed, delay, Ts)
