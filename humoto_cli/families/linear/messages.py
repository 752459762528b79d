"""Messages of a linear run, SI units, every signal by the name the spec gives it.

``/hmt/state`` one per control step at its time ``t``: the states ``x(t)``, the controls
``u(t)`` held from ``t`` (the first control of the step's plan; the last state, after the
last step, shows the last control applied, as a zero-order hold keeps it), the outputs
``y(t) = C x(t) + D u(t)`` and the solve (none on the last state).  ``/hmt/preview``: the
plan of the step, every signal at each interval (states and outputs at the interval's end,
controls over it).
"""

from __future__ import annotations

from ...log.messages import lazy_models, solve_parts, with_solve
from .model import LinearRecord
from .system import split

Signals = dict[str, list[float]]
Plans = dict[str, list[list[float]]]


def _models() -> dict[str, type]:
    """The pydantic models of the messages (the JSON Schemas of the log and of ``schemas/``)."""
    from pydantic import ConfigDict, Field

    from ...log.messages import Message as _M
    from ...log.messages import StateMessage, StepMessage

    class LinearState(StateMessage):
        model_config = ConfigDict(title="hmt.linear.State", extra="forbid")
        states: Signals = Field(description="name -> the state's values at t")
        controls: Signals = Field(description="name -> the control held from t")
        outputs: Signals = Field(description="name -> y = C x + D u at t")

    class LinearPreview(StepMessage):
        model_config = ConfigDict(title="hmt.linear.Preview", extra="forbid")
        T: float = Field(description="interval length (s)")
        states: Plans = Field(description="name -> the planned state at the end of each interval")
        controls: Plans = Field(description="name -> the planned control of each interval")
        outputs: Plans = Field(description="name -> the planned output at the end of each interval")

    CHANNELS = {"/hmt/state": LinearState, "/hmt/preview": LinearPreview}

    return {name: value for name, value in locals().items() if name in MODELS}


#: the models and ``CHANNELS`` (topic -> model), made when first asked for
#: (:func:`humoto_cli.log.messages.lazy_models`)
MODELS = ("LinearState", "LinearPreview", "CHANNELS")
__getattr__ = lazy_models(__name__, MODELS, _models)


def state_message(r: LinearRecord) -> dict:
    return state_from(state_parts(r))


def preview_message(r: LinearRecord) -> dict | None:
    return preview_from(preview_parts(r))


def state_parts(r: LinearRecord) -> tuple:
    """What the ``/hmt/state`` message of ``r`` is made of, taken at its step: its state and
    control (arrays a later step does not change), the system, the solve and the disturbance
    (:func:`humoto_cli.log.messages.solve_parts`), so that the message can be made after the
    step (:func:`state_from`; the log makes it with its batch, ``humoto_cli.sim.run.BATCH``)."""
    return r.t, r.step, r.plant.system, r.x, r.u, *solve_parts(r)


def preview_parts(r: LinearRecord) -> tuple | None:
    """What the ``/hmt/preview`` message of ``r`` is made of, taken at its step: the plan of
    its solve (none without one) and the plant."""
    if r.solution is None:
        return None
    return r.t, r.step, r.plant, r.program_step.plan(r.solution.chi)


def state_from(parts: tuple) -> dict:
    """The ``/hmt/state`` message of :func:`state_parts`."""
    t, step, system, x, u, solve, disturbance = parts
    return with_solve({"t": t, "step": step, "states": split(x, system.states), "controls": split(u, system.controls),
                       "outputs": split(system.output(x, u), system.outputs)}, solve, disturbance)


def preview_from(parts: tuple | None) -> dict | None:
    """The ``/hmt/preview`` message of :func:`preview_parts` (none without a plan)."""
    if parts is None:
        return None
    t, step, plant, plan = parts
    system = plant.system
    pick = lambda sigs: {s.name: plan[s.name].tolist() for s in sigs}  # noqa: E731
    return {"t": t, "step": step, "T": plant.T_ms / 1000, "states": pick(system.states), "controls": pick(system.controls),
            "outputs": pick(system.outputs)}


def final_line(final: dict) -> str:
    """The summary's line about the last state: its states."""
    return "final " + ", ".join(f"{name} [{', '.join(f'{v:.6f}' for v in values)}]" for name, values in final["states"].items())
