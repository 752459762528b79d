"""Messages of a linear run, SI units, every signal by the name the spec gives it.

``/hmt/state`` one per control step at its time ``t``: the states ``x(t)``, the controls
``u(t)`` held from ``t`` (the first control of the step's plan; the last state, after the
last step, shows the last control applied, as a zero-order hold keeps it), the outputs
``y(t) = C x(t) + D u(t)`` and the solve (none on the last state).  ``/hmt/preview``: the
plan of the step, every signal at each interval (states and outputs at the interval's end,
controls over it).
"""

from __future__ import annotations

from ...log.messages import lazy_models, with_step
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
    system = r.plant.system
    return with_step({"t": r.t, "step": r.step, "states": split(r.x, system.states), "controls": split(r.u, system.controls),
                        "outputs": split(system.output(r.x, r.u), system.outputs)}, r)


def preview_message(r: LinearRecord) -> dict | None:
    if r.solution is None:
        return None
    system = r.plant.system
    plan = r.program_step.plan(r.solution.chi)
    pick = lambda sigs: {s.name: plan[s.name].tolist() for s in sigs}  # noqa: E731
    return {"t": r.t, "step": r.step, "T": r.plant.T_ms / 1000, "states": pick(system.states), "controls": pick(system.controls),
            "outputs": pick(system.outputs)}


def final_line(final: dict) -> str:
    """The summary's line about the last state: its states."""
    return "final " + ", ".join(f"{name} [{', '.join(f'{v:.6f}' for v in values)}]" for name, values in final["states"].items())
