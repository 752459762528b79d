"""What a model family provides, and what one compiled scenario of it is.

A family (walking, Pepper, a linear system written in YAML, ...) is one subpackage of
:mod:`humoto_cli.families` exposing ``FAMILY``, an instance of a :class:`Family` subclass.  The
generic code (the closed loop, the CLI, schema generation, the viewer and ``hmt plot``) only
talks to these interfaces; it never asks which family it holds.

The closed loop (:mod:`humoto_cli.sim.loop`) drives a family's :class:`Model`::

    step = model.form()                    # the condensed model of this control step
    hierarchy = program.hierarchy(step)    # the spec's tasks on the step's expressions
    guess = shifted previous plan          # by the layouts the step declares
    solution = solver.solve(hierarchy, guess)
    record = model.record(step, solution)  # the state at t and what was decided
    model.advance(record)                  # the plant moves by one control period
    sinks <- family.messages(record)       # MCAP, summary, user callback

A scenario with ``disturbances`` or a ``plant`` runs a :class:`Plant` (the simulated robot)
besides the controller's model (:mod:`humoto_cli.families.disturbances`); how a run ended and its
metrics come from the family's :meth:`Family.criteria` (:mod:`humoto_cli.sim.outcome`).

Time is in seconds, lengths in metres, angles in radians, world frame z up.
"""

from __future__ import annotations

import importlib
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Protocol

import numpy as np

from ..mpc.affine import Affine, Layout

if TYPE_CHECKING:
    from ..core.hierarchy import Hierarchy, Solution
    from ..spec.documents import Documents
    from ..spec.program import Program, SolverSettings
    from ..spec.yaml_loader import Document


class Step(Protocol):
    """One formed control step: what its tasks are built from.

    ``variables`` name -> size in the order of the decision vector; ``layouts`` name ->
    :class:`Layout` of each variable block (how the plan of that block shifts by one control
    period); ``expressions`` name -> :class:`Affine`; ``regions`` name -> per-row
    ``(lower, upper)``; ``references`` name -> per-row values.  A step may also offer
    ``fresh``: the names of the expressions whose matrices it makes anew at every step (a
    caching hint for :mod:`humoto_cli.spec.structure`, read with ``getattr``)."""

    variables: dict[str, int]
    layouts: dict[str, Layout]
    expressions: Mapping[str, Affine]
    regions: Mapping[str, tuple[np.ndarray, np.ndarray]]
    references: Mapping[str, np.ndarray]


class Record(Protocol):
    """One control step as the sinks see it: the state at ``t``, the step's hierarchy and its
    solve (both ``None`` for the last state, after the last control step)."""

    step: int
    t: float
    solution: Solution | None
    hierarchy: Hierarchy | None
    step_s: float
    disturbance: dict | None  # what disturbed the robot at this step (:mod:`humoto_cli.families.disturbances`)


@dataclass(frozen=True)
class Forcing:
    """An extra acceleration ``a = f / m`` (m/s², world [x, y]) of an external force acting
    over ``[start, end]`` s of the coming control period (``0 <= start < end <= T_s``)."""

    acceleration: np.ndarray
    start: float
    end: float

    def effect(self, response, Ts: float) -> np.ndarray:
        """The state increments ``(2, 3)`` (axis; position, velocity, acceleration) at the end
        of the period, ``response(tau)`` the state of one axis ``tau`` s after a unit extra
        acceleration starts from rest (linear dynamics: the force is a step at ``start``
        minus one at ``end``)."""
        return np.outer(self.acceleration, response(Ts - self.start) - response(Ts - self.end))


class Model(Protocol):
    """The stateful plant and controller model of one run; ``t`` the current time (s)."""

    t: float

    def form(self) -> Step | None:
        """The step at the current state; ``None`` when the run is over.  Raises
        :class:`~humoto_cli.errors.NonFiniteData` when the state is not finite."""

    def record(self, step: Step, solution: Solution) -> Record:
        """The record of the current state and the solution of ``step``."""

    def advance(self, record: Record) -> None:
        """Move the state by one control period under the record's (optimal) plan."""

    def last(self) -> Record:
        """The state after the last control step, without a solution."""


class Plant(Model, Protocol):
    """A model that disturbances can act on (a family opts in by these methods):
    ``MEASURED`` names the components of the state the controller measures (each [x, y],
    SI), ``advance`` takes the command to apply (default: the record's own) and the external
    forces of the period."""

    MEASURED: tuple[str, ...]

    def command(self, record: Record) -> Any:
        """What the robot applies from a step's plan (the first interval's control)."""

    def measured(self) -> dict[str, np.ndarray]:
        """The components of the state the controller measures."""

    def observe(self, measured: dict[str, np.ndarray]) -> None:
        """The next step is formed from ``measured``."""

    def push(self, velocity: np.ndarray) -> None:
        """The CoM (Pepper: base) velocity jumps by ``velocity`` [x, y] (m/s)."""

    def advance(self, record: Record, command: Any = None, forcing: tuple[Forcing, ...] = ()) -> None:
        """One control period under ``command`` and the external ``forcing``."""


@dataclass
class Scenario:
    """A compiled scenario: everything a run needs, built once at load time."""

    name: str
    family: Family
    program: Program
    solver: SolverSettings
    files: dict[str, Path]  # every YAML file read: scenario.yaml, controller.yaml (.extends.yaml ...), robot.yaml
    documents: dict[str, Document]
    spec: Any  # the validated scenario spec
    controller: Any  # the validated controller spec
    robot: Any = None  # the validated robot spec (None for families without one)
    max_steps: int | None = None  # None: the family's model ends the run
    control_period: float = 0.0  # T_s (s)
    preview: bool = True  # write /hmt/preview
    metadata: dict[str, str] = field(default_factory=dict)  # what the viewer needs that the messages do not carry
    #: the compiled disturbances and plant (:class:`humoto_cli.families.disturbances.Disturbances`), if any
    disturbances: Any = None

    def model(self) -> Model:
        """A fresh model at the initial state (each family's scenario subclass builds its own)."""
        raise NotImplementedError

    def run_model(self) -> Model:
        """What the closed loop runs: the model, or with disturbances the controller's model and
        the disturbed plant together."""
        return self.model() if self.disturbances is None else self.disturbances.model(self)

    def mass(self) -> tuple[float | None, str]:
        """The mass (kg) forces and impulses act on, and what to do when it is ``None``."""
        return None, f"the {self.family.name} family's models have none"


def _as_is(message):
    """A message taken whole at its step (a family without message parts: :meth:`Family.message_parts`)."""
    return message


class Family:
    """The interface of a model family.  The defaults below follow the folder's conventions
    (``compile.py`` with ``compile_scenario(family, docs)``, ``messages.py`` with ``CHANNELS``,
    ``state_message``, ``preview_message``, ``plot.py`` with ``plot``), each module imported
    when first used; a subclass overrides what differs."""

    #: the family's name (the log's ``family`` metadata, ``hmt list``)
    name: str = ""
    #: the controller ``model.type`` values this family compiles
    model_types: tuple[str, ...] = ()
    #: whether its scenarios need a ``kind: robot`` document
    needs_robot: bool = True
    #: the model variants ``hmt analyze`` compares: (the controller key, its values, the default
    #: reference); empty: none
    variants: tuple[str, tuple[str, ...], str] = ("", (), "")
    #: the shipped scenario a bare controller is analysed on
    analysis_scenario: str = ""

    @property
    def schema_prefix(self) -> str:
        """The prefix of the family's schema files (``pepper-mpc``, ``hmt-pepper-state``)."""
        return f"{self.name}-"

    # -- specs -------------------------------------------------------------------------------
    def spec_models(self) -> dict[str, type]:
        """Schema file stem -> the pydantic model of a spec kind (``robot``, ``mpc`` ...)."""
        raise NotImplementedError

    def schema_stem(self, kind: str, data: dict) -> str | None:
        """The schema stem of a document of ``kind`` if it belongs to this family."""
        raise NotImplementedError

    def module(self, name: str):
        """The family's own module ``name`` (``messages``, ``compile`` ...), imported once
        (then found in ``sys.modules``: the log asks for it at every step)."""
        full = f"{type(self).__module__}.{name}"
        return sys.modules.get(full) or importlib.import_module(full)

    def criteria(self, scenario: Scenario):
        """How a run of ``scenario`` fails and its metrics: an object with ``check(record) ->
        (outcome, message) | None`` and ``measures(record) -> dict``
        (:mod:`humoto_cli.sim.outcome`), from the family's ``outcome`` module."""
        return self.module("outcome").criteria(scenario)

    def compile(self, docs: Documents) -> Scenario:
        """Validate, check and compile the documents of a scenario (raises SpecError)."""
        return self.module("compile").compile_scenario(self, docs)

    # -- log ---------------------------------------------------------------------------------
    def channels(self) -> dict[str, type]:
        """Topic -> the pydantic model of its JSON messages (``/hmt/state``, ``/hmt/preview``)."""
        return self.module("messages").CHANNELS

    def state_message(self, record: Record) -> dict:
        return self.module("messages").state_message(record)

    def preview_message(self, record: Record) -> dict | None:
        return self.module("messages").preview_message(record)

    def message_parts(self) -> tuple[Callable, Callable, Callable, Callable]:
        """``(state_parts, state_from, preview_parts, preview_from)``: how the log takes a
        step's messages at its step (``*_parts(record)``) and makes them later, with its
        batch (``*_from(parts)``): the messages module's functions of those names when it
        has them (walking, Pepper, linear), else the messages themselves taken at the step
        (:meth:`state_message`, :meth:`preview_message`) and used as they are."""
        messages = self.module("messages")
        if hasattr(messages, "state_parts"):
            return messages.state_parts, messages.state_from, messages.preview_parts, messages.preview_from
        return self.state_message, _as_is, self.preview_message, _as_is

    def final_line(self, final: dict) -> str:
        """The summary's line about the last state."""
        raise NotImplementedError

    def foxglove_scene(self, state: dict, preview: dict | None, metadata: dict[str, str]):
        """``(FrameTransform, SceneUpdate)`` of one step (Foxglove's protobuf messages)."""
        raise NotImplementedError

    def foxglove_encoder(self, metadata: dict[str, str]):
        """What the log serialises :meth:`foxglove_scene` with: an object whose
        ``encode(state, preview)`` gives the two messages' bytes.  By default the messages
        serialised; a family gives a faster one that decodes to the same messages
        (:mod:`humoto_cli.draw.foxglove`'s templates)."""
        from ..draw.foxglove import SerialisedScene

        return SerialisedScene(self, metadata)

    def trajectory(self, record: Record) -> np.ndarray:
        """The positions ``hmt analyze`` compares between model variants (m)."""
        raise NotImplementedError

    # -- seeing the runs ---------------------------------------------------------------------
    def viewer_scene(self, server, run, index: int):
        """The viser handles of ``run`` under ``/runs/<index>``: an object with ``show(k)``."""
        raise NotImplementedError

    def plane(self, run) -> np.ndarray:
        """The points (K, 2) the viewer frames its camera on: the CoP path by default."""
        from ..draw.geometry import cop_of

        return cop_of(run)

    def status_text(self, state: dict) -> str:
        """A few words about a state for the viewer's status line (the phase, the heading)."""
        return ""

    def timeseries(self, run) -> dict[str, dict[str, np.ndarray]]:
        """The viewer's plots: title -> {label: values over the run's steps}."""
        raise NotImplementedError

    def plot(self, axes, runs: list, colors: tuple[str, ...]) -> None:
        """Draw ``runs`` on three matplotlib axes (the plane, and two over time)."""
        self.module("plot").plot(axes, runs, colors)
