"""Messages of a Pepper run (design.md "Simulation output"), world frame, SI units.

``/hmt/state`` one per control step at its time ``t``: base (position [x, y], velocity,
acceleration, yaw, angular velocity), body (position [x, y, z], velocity, acceleration),
the CoP (world, from the state), the wheel speeds and which exceed the limit, the solve;
one more after the last step, the state the run ended in (no solve).
``/hmt/preview``: the plan of the step (base, body and CoP at the end of every interval,
the headings).  ``/hmt/run``: how the run ended (as for walking).
"""

from __future__ import annotations

import numpy as np
from ...log.messages import Vec2, Vec3, floats as _l, lazy_models, solve_parts, with_solve
from .model import PepperRecord


def _models() -> dict[str, type]:
    """The pydantic models of the messages (the JSON Schemas of the log and of ``schemas/``)."""
    from pydantic import ConfigDict, Field

    from ...log.messages import Message as _M
    from ...log.messages import StateMessage, StepMessage

    class Base(_M):
        position: Vec2 = Field(description="base CoM [x, y] (m)")
        velocity: Vec2
        acceleration: Vec2
        yaw: float = Field(description="heading (rad)")
        angular_velocity: float = Field(description="commanded angular velocity at t (rad/s)")

    class Body(_M):
        position: Vec3 = Field(description="body CoM [x, y, z] (m)")
        velocity: Vec2
        acceleration: Vec2

    class Wheels(_M):
        velocity: list[float] = Field(description="wheel speeds (rad/s), the wheels in the robot's order")
        saturated: list[bool] = Field(description="|speed| > the robot's max_wheel_velocity")

    class PepperState(StateMessage):
        model_config = ConfigDict(title="hmt.pepper.State", extra="forbid")
        base: Base
        body: Body
        cop: Vec2 = Field(description="CoP (world, m)")
        wheels: Wheels

    class PepperPreview(StepMessage):
        model_config = ConfigDict(title="hmt.pepper.Preview", extra="forbid")
        T: float = Field(description="interval length (s)")
        yaw: list[float] = Field(description="heading at the end of each interval (rad)")
        base: list[Vec2] = Field(description="planned base position at the end of each interval (world)")
        body: list[Vec2]
        cop: list[Vec2]

    CHANNELS = {"/hmt/state": PepperState, "/hmt/preview": PepperPreview}

    return {name: value for name, value in locals().items() if name in MODELS}


#: the models and ``CHANNELS`` (topic -> model), made when first asked for
#: (:func:`humoto_cli.log.messages.lazy_models`)
MODELS = ("Base", "Body", "Wheels", "PepperState", "PepperPreview", "CHANNELS")
__getattr__ = lazy_models(__name__, MODELS, _models)


def state_message(r: PepperRecord) -> dict:
    return state_from(state_parts(r))


def preview_message(r: PepperRecord) -> dict:
    return preview_from(preview_parts(r))


def state_parts(r: PepperRecord) -> tuple:
    """What the ``/hmt/state`` message of ``r`` is made of, taken at its step: the record's
    state, commanded angular velocity, body height, CoP, wheel speeds and their saturation
    (objects a later step does not change), the ``solver`` part and the disturbance, so that
    the message can be made after the step (:func:`state_from`; the log makes it with its
    batch, ``humoto_cli.sim.run.BATCH``)."""
    return r.t, r.step, r.state, r.angular_velocity, r.body_height, r.cop, r.wheels, r.wheels_saturated, *solve_parts(r)


def preview_parts(r: PepperRecord) -> tuple:
    """The parts of the ``/hmt/preview`` message: the plan and the horizon (its headings, T)."""
    return r.t, r.step, r.plan(), r.horizon


def state_from(parts: tuple) -> dict:
    """The ``/hmt/state`` message of :func:`state_parts`."""
    t, step, st, angular_velocity, body_height, cop, wheels, saturated, solve, disturbance = parts
    (bp, bv, ba), (dp, dv, da) = _columns(st.base), _columns(st.body)
    return with_solve({
        "t": t, "step": step,
        "base": {"position": bp, "velocity": bv, "acceleration": ba, "yaw": float(st.yaw), "angular_velocity": float(angular_velocity)},
        "body": {"position": dp + [body_height], "velocity": dv, "acceleration": da},
        "cop": _l(cop),
        "wheels": {"velocity": _l(wheels), "saturated": saturated.tolist()},
    }, solve, disturbance)


def _columns(a) -> list[list[float]]:
    """The columns (position, velocity, acceleration) of a ``(2, 3)`` state as lists of floats."""
    return a.T.tolist() if a.dtype == np.float64 else [_l(c) for c in a.T]


def preview_from(parts: tuple) -> dict:
    """The ``/hmt/preview`` message of :func:`preview_parts`."""
    t, step, plan, horizon = parts
    return {"t": t, "step": step, "T": horizon.T, "yaw": _l(horizon.thetas),
            "base": plan["base_position"].tolist(), "body": plan["body_position"].tolist(), "cop": plan["cop"].tolist()}


def final_line(final: dict) -> str:
    """The summary's line about the last state."""
    b = final["base"]
    return f"final base [{b['position'][0]:.6f}, {b['position'][1]:.6f}] m, yaw {b['yaw']:.6f} rad"
