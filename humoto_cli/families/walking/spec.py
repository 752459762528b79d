"""Walking's spec kinds: ``kind: robot`` (feet), ``kind: mpc`` (the point-mass model, the
gait) and ``kind: scenario`` (CoM velocity references, an external wrench).

Units: metres, seconds, radians; durations whole milliseconds (:mod:`humoto_cli.spec.mpc`).
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import ConfigDict, Field, PositiveInt, field_validator, model_validator

from ...spec.mpc import Duration, MpcSolverSpec, MpcTaskSpec, OutputSpec, ScenarioBase, Seconds, Vec2, Vec3
from ...spec.problem import Entry, Strict


# -- robot -----------------------------------------------------------------------------------
class FeetSpec(Strict):
    """Foot geometry (m); footstep bounds are in the frame of the preceding support foot."""

    max_step_length: float = Field(gt=0)
    min_feet_distance: float = Field(gt=0)
    max_feet_distance: float = Field(gt=0)
    default_feet_distance: float = Field(gt=0, description="distance of the feet in an aligned double support")
    foot_length: float = Field(gt=0)
    foot_width: float = Field(gt=0)

    @model_validator(mode="after")
    def _ordered(self) -> FeetSpec:
        if self.min_feet_distance > self.max_feet_distance:
            raise ValueError("min_feet_distance > max_feet_distance")
        return self


class PointMassStateSpec(Strict):
    """The CoM (world frame, m, m/s, m/s²); z of the position is its constant height."""

    position: Vec3
    velocity: Vec3 = [0.0, 0.0, 0.0]
    acceleration: Vec3 = [0.0, 0.0, 0.0]

    @field_validator("position")
    @classmethod
    def _above_ground(cls, v: list[float]) -> list[float]:
        if not v[2] > 0:
            raise ValueError(f"the CoM height z = {v[2]} m must be positive (the point mass walks at that constant "
                             "height, omega = sqrt(g / z))")
        return v


class FootStateSpec(Strict):
    position: Vec3
    yaw: float = 0.0


class FeetStateSpec(Strict):
    left: FootStateSpec
    right: FootStateSpec


class InitialStateSpec(Strict):
    """The state at t = 0: CoM (world frame; z is the constant CoM height) and feet."""

    stance: Literal["ds", "lss", "rss"] = "ds"
    com: PointMassStateSpec
    feet: FeetStateSpec



class RobotSpec(Strict):
    model_config = ConfigDict(title="hmt robot", json_schema_extra={"$id": "https://hmt.dev/schemas/robot.schema.json"})
    kind: Literal["robot"]
    name: str
    mass: float | None = Field(None, gt=0, allow_inf_nan=False, description="kg; needed by a com_jerk controller (WPG v.03)")
    feet: FeetSpec
    initial_state: InitialStateSpec


# -- controller ------------------------------------------------------------------------------
class HorizonSpec(Strict):
    N: PositiveInt = Field(16, description="number of sampling intervals")
    T: Duration = Field(0.1, description="sampling interval (s)")
    T_s: Duration | None = Field(None, description="control (sub-sampling) period (s); default T; T must be a multiple of it")
    T_tds: Duration | None = Field(None, description="length of a transitional double support interval (s); default T")


class PointMassModelSpec(Strict):
    type: Literal["point_mass"]
    control: Literal["cop_position", "com_jerk"] = Field(
        description="cop_position: the CoP at the end of each interval (WPG v.04, 1.17-1.27); com_jerk: the CoM jerk "
        "with an external wrench at the CoM (WPG v.03, 3.1-3.31)")
    gravity: float = Field(9.8, gt=0)
    wrench: Literal["predicted", "decision"] = Field(
        "predicted", description="com_jerk: the wrench of the horizon is predicted from the measured one (3.40-3.41), or "
        "is a decision variable of the QP (the leader, 3.52-3.53)")
    prediction: Literal["constant", "linear"] = Field(
        "constant", description="com_jerk: the measured wrench held over the horizon (3.40, the constant-acceleration model "
        "of the partner) or extrapolated at its measured rate (3.41, the constant-jerk model)")
    object_offset: Literal["constant", "predicted_com"] = Field(
        "constant", description="com_jerk, a carried object: its offset from the CoM held constant (3.46), or the object "
        "moving at the reference velocity and the offset following the predicted CoM (3.47-3.49)")
    parametrisation: Literal["auto", "cop", "dcm"] = Field(
        "auto", description="cop_position: the solver's variables, the same optimum either way: cop (the CoP, 2.18), dcm (the "
        "divergent component of motion, well conditioned at long horizons), auto (dcm when e^(2 omega N T) > 1e8)")

    @model_validator(mode="after")
    def _parametrised(self) -> PointMassModelSpec:
        if self.parametrisation == "dcm" and self.control != "cop_position":
            raise ValueError("parametrisation dcm needs control cop_position")
        return self


Stance = Literal["ds", "lss", "rss"]


class GaitSpec(Strict):
    """Stance state machine: first stance -> TDS -> SS -> TDS -> ... -> last stance."""

    single_support: Duration = 0.7
    transitional_double_support: Duration = 0.1
    first_stance: Stance = "ds"
    first_stance_duration: Duration = 0.3
    first_single_support: Literal["lss", "rss", "none"] = Field("rss", description="rss: the left foot steps first; none: no steps")
    steps: int = Field(7, ge=0, description="number of single supports (1 is not supported)")
    last_stance: Literal["ds"] = "ds"
    last_stance_duration: Duration = 2.9
    yaw_increment: float = Field(0.0, description="rad added to the stepping foot's yaw at every step")
    step_height: float = Field(0.07, ge=0, description="apex of the swing foot above the ground (m)")

    @field_validator("steps")
    @classmethod
    def _not_one(cls, v: int) -> int:
        if v == 1:
            raise ValueError("exactly one step is not supported by the stance state machine (use 0 or >= 2)")
        return v


class VariablesSpec(Strict):
    """The decision variables and their names (2.1): the CoP of every interval in the frame
    of its support, the variable footsteps each in the frame of the preceding footstep."""

    cop: Literal["support_frames"] = "support_frames"
    footsteps: Literal["previous_footstep_frames"] = "previous_footstep_frames"


class MpcSpec(Strict):
    model_config = ConfigDict(title="hmt mpc", json_schema_extra={"$id": "https://hmt.dev/schemas/mpc.schema.json"})
    kind: Literal["mpc"]
    name: str | None = None
    robot: str = Field(description="a kind: robot file, relative to this file")
    horizon: HorizonSpec = HorizonSpec()
    model: PointMassModelSpec
    gait: GaitSpec = GaitSpec()
    variables: VariablesSpec = VariablesSpec()
    expressions: dict[str, str] = Field({}, description="name -> affine expression of the model's expressions")
    tasks: dict[str, MpcTaskSpec]
    hierarchy: list[list[Entry]] = Field(description="levels, highest priority first")
    solver: MpcSolverSpec = MpcSolverSpec()


# -- scenario --------------------------------------------------------------------------------
class ScheduledValue(Strict):
    at: float = Field(ge=0, description="from this time on (s)")
    value: Vec2


Reference = Union[Vec2, Annotated[list[ScheduledValue], Field(min_length=1)]]


class ReferencesSpec(Strict):
    """CoM velocity references (m/s) in the frame of each stance: a constant [x, y] or a
    schedule ``[{at: 0, value: [..]}, {at: 2.0, value: [..]}]`` (piece-wise constant)."""

    com_velocity: Reference
    first_stance_com_velocity: Reference | None = Field(None, description="default: com_velocity")
    last_stance_com_velocity: Reference = [0.0, 0.0]


class CarriedObjectSpec(Strict):
    mass: float = Field(ge=0, allow_inf_nan=False, description="kg")
    offset: Vec3 = Field(description="object CoM relative to the robot CoM (m, world axes), held there")


class WrenchSegmentSpec(Strict):
    """From ``at`` on: ``force + force_rate (t - at)`` and the same for the torque, in the
    sensor frame."""

    at: float = Field(ge=0, description="s")
    force: Vec3 = [0.0, 0.0, 0.0]
    torque: Vec3 = [0.0, 0.0, 0.0]
    force_rate: Vec3 = Field([0.0, 0.0, 0.0], description="N/s")
    torque_rate: Vec3 = Field([0.0, 0.0, 0.0], description="N·m/s")


class SensorFrameSpec(Strict):
    position: Vec3 = Field([0.0, 0.0, 0.0], description="origin relative to the robot CoM (m, world axes)")
    yaw: float = Field(0.0, description="rad, about z")


class PartnerSpec(Strict):
    """A partner's wrench on the robot: a time profile measured in a sensor frame (moved to
    the CoM, 3.42-3.43), and a resistance to the robot's velocity ``-damping ċ``."""

    profile: list[WrenchSegmentSpec] = []
    frame: SensorFrameSpec = SensorFrameSpec()
    damping: float = Field(0.0, ge=0, description="N·s/m")


class ExternalWrenchSpec(Strict):
    object: CarriedObjectSpec | None = None
    partner: PartnerSpec | None = None


class ScenarioSpec(ScenarioBase):
    model_config = ConfigDict(title="hmt scenario", json_schema_extra={"$id": "https://hmt.dev/schemas/scenario.schema.json"})
    initial_state: InitialStateSpec | None = Field(None, description="default: the robot's")
    references: ReferencesSpec
    external_wrench: ExternalWrenchSpec | None = Field(None, description="what acts on the robot besides its feet (com_jerk controllers)")
    duration: Union[Seconds, Literal["until_plan_ends"]] = "until_plan_ends"
    output: OutputSpec = OutputSpec()
