"""The spec of what a scenario does to its robot besides control (``disturbances``, ``plant``)
and of how a run is judged (``outcome``), shared by every family (:class:`~.mpc.ScenarioBase`).

Units: seconds, metres, m/s, newtons, N·s, kilograms.  ``disturbances`` is a list of
one-key mappings::

    disturbances:
      - push: {at: 1.5, velocity: [0, 0.3]}         # the CoM (Pepper: base) velocity jumps by 0.3 m/s in y
      - push: {at: 2.0, impulse: [10, 0]}           # N·s, divided by the robot's mass
      - force: {from: 1.0, duration: 0.2, force: [0, 50]}   # N on the CoM (Pepper: the base)
      - noise: {std: {com_position: 0.001, com_velocity: [0.01, 0.02]}, seed: 3}
      - delay: {steps: 1}                           # the plan applied one control period late

What each does to the simulated robot: :mod:`humoto_cli.families.disturbances`; the criteria of the
outcome and the metrics: :mod:`humoto_cli.sim.outcome` and each family's ``outcome`` module.
"""

from __future__ import annotations

from typing import Annotated, Union

from pydantic import Field, NonNegativeInt, model_validator

from .problem import Strict
from .vectors import Vec2

Time = Annotated[float, Field(ge=0, allow_inf_nan=False, description="s")]
Std = Annotated[float, Field(ge=0, allow_inf_nan=False)]


class PushSpec(Strict):
    """An instantaneous change of the CoM velocity (Pepper: of the base; linear: of the state
    named ``velocity``, if it has 2 components) at ``at``, a whole number of control periods:
    ``velocity`` (m/s, world) or ``impulse`` (N·s, world) / mass."""

    at: Time
    velocity: Vec2 | None = Field(None, description="the velocity change [x, y] (m/s, world)")
    impulse: Vec2 | None = Field(None, description="the impulse [x, y] (N·s, world), divided by the robot's mass")

    @model_validator(mode="after")
    def _one(self) -> PushSpec:
        if (self.velocity is None) == (self.impulse is None):
            raise ValueError("a push has exactly one of 'velocity' (m/s) and 'impulse' (N·s)")
        return self


class ForceSpec(Strict):
    """A constant horizontal force on the simulated robot's CoM (Pepper: its base) over
    ``[from, from + duration]``; the controller does not know it (unlike WPG v.03's
    predicted wrench), it sees only what the force does to the state."""

    start: Time = Field(alias="from", description="s")
    duration: float = Field(gt=0, allow_inf_nan=False, description="s")
    force: Vec2 = Field(description="[x, y] (N, world)")


class NoiseSpec(Strict):
    """Gaussian noise on the state the controller measures, drawn at every control step from
    one generator seeded with ``seed`` (the same seed, the same run).  ``std``: component of
    the measured state (walking: com_position, com_velocity, com_acceleration; Pepper:
    base_position, base_velocity, base_acceleration, body_position, body_velocity,
    body_acceleration; linear: every state by its name) -> its standard deviation, one number
    or one per row ([x, y]), SI."""

    std: dict[str, Union[Std, Annotated[list[Std], Field(min_length=1)]]] = Field(min_length=1)
    seed: int = 0


class DelaySpec(Strict):
    """The plan is applied ``steps`` control periods after it was computed (an actuation
    delay); until the first plan arrives the robot applies the first one."""

    steps: NonNegativeInt = Field(description="control periods")


class Push(Strict):
    push: PushSpec


class Force(Strict):
    force: ForceSpec


class Noise(Strict):
    noise: NoiseSpec


class Delay(Strict):
    delay: DelaySpec


Disturbance = Union[Push, Force, Noise, Delay]


class OutcomeSpec(Strict):
    """The thresholds of a run's outcome (:mod:`humoto_cli.sim.outcome`); each applies to the
    families named."""

    fall_time: float | None = Field(None, gt=0, allow_inf_nan=False, description=(
        "walking: fell when the capture point stays beyond the reachable region longer than this (s); "
        "default: one step, single + transitional double support"))
    reach: float | None = Field(None, ge=0, allow_inf_nan=False, description=(
        "walking: how far beyond its support region the robot can still step (m); default: the robot's feet.max_step_length"))
    fall_distance: float = Field(0.25, gt=0, allow_inf_nan=False, description=(
        "walking: fell when the CoM is farther than this from the support region (m)"))
    cop_tolerance: float = Field(0.01, ge=0, allow_inf_nan=False, description=(
        "pepper: fell when the CoP leaves the base square by more than this (m)"))
    divergence_distance: float = Field(0.5, gt=0, allow_inf_nan=False, description=(
        "diverged when the CoM (Pepper: the body) is farther than this from the support (m)"))
