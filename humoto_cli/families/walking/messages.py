"""Messages of a walking run (design.md "Simulation output"), world frame, SI units.

``/hmt/state`` one per control step at its time ``t``: the CoM state, the CoP (the end
point of the previous interval's plan, where the dynamics put it), the feet (the swinging
foot where its trajectory is), the support that holds the CoP now (frame and CoP bounds in
it), the swing foot, and the solve of this step; one more after the last step, the state
the run ended in (no solve).  ``/hmt/preview``: the plan of the step
(CoP and CoM at the end of every interval, the variable footsteps).  ``/hmt/run``: how the
run ended (:mod:`humoto_cli.log.messages`).  The pydantic models give the JSON Schemas (in the file and in ``schemas/``);
messages are written from plain dicts built by the functions below.
"""

from __future__ import annotations

from operator import attrgetter
from typing import Literal, Optional

import orjson

from ...log.messages import Vec2, Vec3, lazy_models, solve_parts, with_solve
from .model import StepRecord


def _models() -> dict[str, type]:
    """The pydantic models of the messages (the JSON Schemas of the log and of ``schemas/``)."""
    from pydantic import ConfigDict, Field

    from ...log.messages import Message as _M
    from ...log.messages import StateMessage, StepMessage

    class PointMass(_M):
        position: Vec3
        velocity: Vec3
        acceleration: Vec3

    class FootPose(_M):
        position: Vec3
        yaw: float = Field(description="rad")

    class Feet(_M):
        left: FootPose
        right: FootPose

    class Frame(_M):
        position: Vec2
        yaw: float

    class Support(_M):
        phase: Literal["ds", "lss", "rss", "tds"]
        frame: Frame
        cop_lower: Vec2 = Field(description="CoP bounds in the support frame (m)")
        cop_upper: Vec2

    class Swing(_M):
        foot: Literal["left", "right"]
        position: Vec3
        velocity: Vec3
        acceleration: Vec3 = Field(description="desired acceleration of the cubic now (2.59-2.60)")
        jerk: Vec3 = Field(description="initial jerk of x, y (2.61-2.62); z is 0")

    class WrenchPrediction(_M):
        force: list[Vec3] = Field(description="at the end of each interval (N)")
        torque: list[Vec3] = Field(description="about the CoM (N·m)")

    class Wrench(_M):
        force: Vec3 = Field(description="on the robot at its CoM, world axes (N)")
        torque: Vec3 = Field(description="about the CoM, world axes (N·m)")
        predicted: Optional[WrenchPrediction] = Field(None, description="the plan's wrench over the horizon (not on the last state)")

    class WalkingState(StateMessage):
        model_config = ConfigDict(title="hmt.walking.State", extra="forbid")
        com: PointMass
        cop: Vec2
        feet: Feet
        support: Support
        swing: Optional[Swing] = None
        wrench: Optional[Wrench] = Field(None, description="WPG v.03: the external wrench acting now (measured, with the decided part) and predicted")

    class WalkingPreview(StepMessage):
        model_config = ConfigDict(title="hmt.walking.Preview", extra="forbid")
        intervals: list[float] = Field(description="interval lengths (s)")
        phases: list[str] = Field(description="support of each interval's end")
        cop: list[Vec2] = Field(description="planned CoP at the end of each interval (world)")
        com: list[Vec2] = Field(description="planned CoM at the end of each interval (world)")
        footsteps: list[Vec2] = Field(description="planned variable footsteps (world)")

    CHANNELS = {"/hmt/state": WalkingState, "/hmt/preview": WalkingPreview}

    return {name: value for name, value in locals().items() if name in MODELS}


#: the models and ``CHANNELS`` (topic -> model), made when first asked for
#: (:func:`humoto_cli.log.messages.lazy_models`)
MODELS = ("PointMass", "FootPose", "Feet", "Frame", "Support", "Swing", "WrenchPrediction", "Wrench", "WalkingState", "WalkingPreview", "CHANNELS")
__getattr__ = lazy_models(__name__, MODELS, _models)


def state_message(r: StepRecord) -> dict:
    return state_from(state_parts(r))


def preview_message(r: StepRecord) -> dict:
    """The ``/hmt/preview`` message of ``r``, lists of floats and strings (:func:`preview_from`
    gives it as the log encodes it)."""
    return _preview(preview_parts(r), _horizon_lists)


def state_parts(r: StepRecord) -> tuple:
    """What the ``/hmt/state`` message of ``r`` is made of, taken at its step: the record's
    state, CoP, support, swing, wrench and disturbance (objects a later step does not
    change), and what is computed from the step's solve (the wrench's prediction, the
    ``solver`` part), so that the message can be made after the step (:func:`state_from`; the
    log makes it with its batch, ``humoto_cli.sim.run.BATCH``)."""
    return (r.t, r.step, r.state, r.cop, r.support, r.swing, r.wrench, None if r.wrench is None else r.wrench_prediction(),
            *solve_parts(r))


def preview_parts(r: StepRecord) -> tuple:
    """What the ``/hmt/preview`` message of ``r`` is made of, taken at its step (the plan and
    the horizon)."""
    return r.t, r.step, r.plan(), r.preview


def state_from(parts: tuple) -> dict:
    """The ``/hmt/state`` message of :func:`state_parts` (the record's vectors are float64
    arrays: their ``tolist``, the same floats as :func:`humoto_cli.log.messages.floats`)."""
    t, step, st, cop, sup, swing, wrench, pred, solve, disturbance = parts
    x, vx, ax, y, vy, ay = st.cstate.tolist()
    feet = {}
    for side, f in st.feet.items():  # (a loop: cheaper than a comprehension's function for two feet)
        feet[side] = {"position": f.position.tolist(), "yaw": float(f.yaw)}
    if swing is not None:  # the swinging foot where the swing trajectory has it (StepRecord.feet)
        side, sw = swing
        position = sw.position.tolist()  # (read once, copied for the swing's part: no list shared in a message)
        feet[side] = {"position": position, "yaw": feet[side]["yaw"]}
    msg = {
        "t": t, "step": step,
        "com": {"position": [x, y, st.com_height], "velocity": [vx, vy, 0.0], "acceleration": [ax, ay, 0.0]},
        "cop": cop.tolist(),
        "feet": feet,
        "support": {"phase": sup.phase._value_, "frame": {"position": sup.position.tolist(), "yaw": float(sup.yaw)},
                    "cop_lower": sup.lower.tolist(), "cop_upper": sup.upper.tolist()},
    }
    if wrench is not None:
        w = wrench.tolist()
        msg["wrench"] = {"force": w[:3], "torque": w[3:]}
        if pred is not None:
            msg["wrench"]["predicted"] = {"force": pred[:, :3].tolist(), "torque": pred[:, 3:].tolist()}
    if swing is not None:
        side, sw = swing
        msg["swing"] = {"foot": side, "position": position.copy(), "velocity": sw.velocity.tolist(),
                        "acceleration": sw.acceleration.tolist(), "jerk": sw.jerk.tolist()}
    return with_solve(msg, solve, disturbance)


def preview_from(parts: tuple) -> dict:
    """The ``/hmt/preview`` message of :func:`preview_parts` as the log encodes it: the
    horizon's intervals and phases as their JSON (:func:`_horizon_json`); the JSON of
    :func:`preview_message`, byte for byte (:func:`humoto_cli.log.mcap_log.json_bytes`)."""
    return _preview(parts, _horizon_json)


def _preview(parts: tuple, horizon_pieces) -> dict:
    """The ``/hmt/preview`` message of :func:`preview_parts`, the horizon's intervals and
    phases as ``horizon_pieces(horizon)`` gives them (:func:`_horizon_lists` or
    :func:`_horizon_json`)."""
    t, step, plan, horizon = parts
    intervals, phases = horizon_pieces(horizon)
    return {"t": t, "step": step, "intervals": intervals, "phases": phases,
            "cop": plan["cop"].tolist(), "com": plan["com"].tolist(), "footsteps": plan["footsteps"].tolist()}


def _horizon_json(p) -> tuple[orjson.Fragment, orjson.Fragment]:
    """:func:`_horizon_lists` as JSON (``orjson.Fragment``), made once per horizon (in its
    ``derived``)."""
    return p.derive("message_json", lambda: tuple(orjson.Fragment(orjson.dumps(v)) for v in _horizon_lists(p)))


def _horizon_lists(p) -> tuple[list[float], list[str]]:
    """The ``intervals`` and ``phases`` of a preview message: the horizon's, made once per
    horizon (in its ``derived``; the lists are shared by the messages of its steps, not to be
    changed)."""
    def make():
        phases = [s.type.value for s in p.states]  # (the preview's few stances, not one per interval)
        return list(map(_T, p.intervals)), [phases[k] for k in map(_STATE, p.intervals)]

    return p.derive("message", make)


_T, _STATE = attrgetter("T"), attrgetter("state")


def final_line(final: dict) -> str:
    """The summary's line about the last state."""
    c = final["com"]["position"]
    return f"final CoM [{c[0]:.6f}, {c[1]:.6f}, {c[2]:.6f}] m; phase {final['support']['phase']}"
