"""Pepper's spec kinds: ``kind: robot`` with a wheeled ``base`` and a ``body``, ``kind: mpc``
with ``model.type: two_point_mass``, ``kind: scenario`` with a ``motion`` (manual Part III).

Units: metres, seconds, radians; durations are whole milliseconds.  Frames: world x forward
at yaw 0, y left, z up; the body bounds and the wheels are in the base frame; a segment's
velocity is in the robot frame.
"""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field, PositiveInt, model_validator

from ...spec.problem import Entry, Strict
from ...spec.mpc import Duration, MpcSolverSpec, MpcTaskSpec, OutputSpec, ScenarioBase, Vec2


# -- robot -----------------------------------------------------------------------------------
class BaseSpec(Strict):
    mass: float = Field(gt=0, description="kg")
    com_height: float = Field(gt=0, description="height of the base CoM (m), constant")
    support_radius: float = Field(gt=0, description="radius r of the circular support (m); the CoP stays in the inscribed square, half-side r/√2")
    max_velocity: float = Field(gt=0, description="nominal base speed v̄ (m/s); bounded by the square ±v̄/√2 per axis")
    max_acceleration: float = Field(gt=0, description="nominal base acceleration ā (m/s²); the square ±ā/√2 per axis")


class BodyBoundsSpec(Strict):
    lower: Vec2 = Field(description="[x, y] of the body CoM relative to the base CoM, base frame (m)")
    upper: Vec2

    @model_validator(mode="after")
    def _ordered(self) -> BodyBoundsSpec:
        if any(lo > hi for lo, hi in zip(self.lower, self.upper)):
            raise ValueError("lower > upper")
        return self


class BodySpec(Strict):
    mass: float = Field(gt=0, description="kg")
    com_height: float = Field(gt=0, description="height of the body CoM (m), constant")
    offset_bounds: BodyBoundsSpec


class WheelSpec(Strict):
    position: Vec2 = Field(description="contact point in the base frame (m)")
    yaw: float = Field(description="yaw of the wheel frame (rad): it rolls along (sin yaw, -cos yaw)")
    radius: float = Field(gt=0, description="m")


class MassStateSpec(Strict):
    position: Vec2 = Field(description="[x, y] world (m)")
    velocity: Vec2 = [0.0, 0.0]
    acceleration: Vec2 = [0.0, 0.0]


class PepperInitialStateSpec(Strict):
    base: MassStateSpec
    body: MassStateSpec
    yaw: float = Field(0.0, description="heading of the base (rad)")


class WheeledRobotSpec(Strict):
    model_config = ConfigDict(title="hmt wheeled robot (Pepper)",
                              json_schema_extra={"$id": "https://hmt.dev/schemas/pepper-robot.schema.json"})
    kind: Literal["robot"]
    name: str
    gravity: float = Field(9.8, gt=0, description="m/s² (the original's constant)")
    base: BaseSpec
    body: BodySpec
    wheels: list[WheelSpec] = Field(min_length=1)
    max_wheel_velocity: float = Field(gt=0, description="rad/s, each wheel")
    initial_state: PepperInitialStateSpec


# -- controller ------------------------------------------------------------------------------
class PepperHorizonSpec(Strict):
    N: PositiveInt = Field(15, description="number of sampling intervals")
    T: Duration = Field(0.1, description="sampling interval (s)")
    T_s: Duration | None = Field(None, description="control period (s); default T; T must be a multiple of it")


class TwoPointMassModelSpec(Strict):
    type: Literal["two_point_mass"]
    version: Literal["basic", "v1", "v1_sparse", "v2", "v3"] = Field(
        "v1_sparse", description="control parametrisation: basic (jerks, 1.5), v1 (base velocity, 1.6), v1_sparse "
        "(1.7), v2 (base velocity and body offset, 1.8), v3 (base velocity and CoP, 1.9)")


class PepperMpcSpec(Strict):
    model_config = ConfigDict(title="hmt mpc (Pepper)",
                              json_schema_extra={"$id": "https://hmt.dev/schemas/pepper-mpc.schema.json"})
    kind: Literal["mpc"]
    name: str | None = None
    robot: str = Field(description="a kind: robot file, relative to this file")
    horizon: PepperHorizonSpec = PepperHorizonSpec()
    model: TwoPointMassModelSpec
    expressions: dict[str, str] = Field({}, description="name -> affine expression of the model's expressions")
    tasks: dict[str, MpcTaskSpec]
    hierarchy: list[list[Entry]] = Field(description="levels, highest priority first")
    solver: MpcSolverSpec = MpcSolverSpec()


# -- scenario --------------------------------------------------------------------------------
class SegmentSpec(Strict):
    """One part of a motion: a base velocity (robot frame) or a position (world) to hold, and
    an angular velocity of the heading, for ``duration`` s.  Neither: stand still."""

    duration: Duration
    velocity: Vec2 | None = Field(None, description="m/s, robot frame")
    position: Vec2 | None = Field(None, description="m, world")
    angular_velocity: float = Field(0.0, description="rad/s")

    @model_validator(mode="after")
    def _one_target(self) -> SegmentSpec:
        if self.velocity is not None and self.position is not None:
            raise ValueError("a segment has a velocity or a position, not both")
        return self


class PepperScenarioSpec(ScenarioBase):
    model_config = ConfigDict(title="hmt scenario (Pepper)",
                              json_schema_extra={"$id": "https://hmt.dev/schemas/pepper-scenario.schema.json"})
    initial_state: PepperInitialStateSpec | None = Field(None, description="default: the robot's")
    motion: list[SegmentSpec] = Field(min_length=1, description="segments, in order; the run lasts their total duration")
    output: OutputSpec = OutputSpec()
