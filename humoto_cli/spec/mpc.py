"""The spec parts every MPC family shares: durations, vectors, tasks on expressions, the
solver of a controller, the base of a scenario and its output.

Units: metres, seconds, radians.  Durations are given in seconds and must be whole
milliseconds (the closed loops count time in integer milliseconds so that sampling
remainders are exact).  A controller names its robot by a path relative to its own file; a
scenario names its controller the same way (or by a shipped name, ``wpg04/controller``).
"""
from __future__ import annotations

import math
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BeforeValidator, Field, model_validator

from .disturbances import Disturbance, OutcomeSpec
from .problem import SolverSpec, Strict
from .vectors import Vec2, Vec3  # noqa: F401  (the families' specs import them from here)
Seconds = Annotated[float, Field(gt=0, allow_inf_nan=False, description="seconds (whole milliseconds)")]


def milliseconds(seconds: float) -> int:
    ms = seconds * 1000
    if not math.isfinite(ms):
        raise ValueError(f"{seconds} s is beyond any number of milliseconds")
    if abs(round(ms) - ms) > 1e-6:
        raise ValueError(f"{seconds} s is not a whole number of milliseconds")
    return round(ms)


def _whole_ms(v):
    """A positive duration must be a whole number of milliseconds, at least one."""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        try:
            seconds = float(v)
        except OverflowError:
            raise ValueError("a duration beyond any floating-point number") from None
        if math.isfinite(seconds) and seconds > 0 and milliseconds(seconds) == 0:
            raise ValueError(f"{v} s is shorter than a millisecond")
    return v


Duration = Annotated[Seconds, BeforeValidator(_whole_ms)]


Target = Union[float, list[float], str]


class MpcTaskSpec(Strict):
    """Rows on an expression: ``within`` a region the model provides (or ``lower`` /
    ``upper`` numbers), or ``equals`` / ``track`` a target (a number, a list, or a reference
    the model provides such as ``walk_velocity``).  A task's rows are scaled by ``gain``: the
    squared norm of its violation is weighted by gain²."""

    expression: str
    within: str | None = Field(None, description="a region: cop_support, footstep_region, footstep_fixed")
    lower: float | list[float] | None = None
    upper: float | list[float] | None = None
    equals: Target | None = None
    track: Target | None = None
    gain: float = Field(1.0, gt=0, allow_inf_nan=False)

    @model_validator(mode="after")
    def _one_form(self) -> MpcTaskSpec:
        forms = [self.within is not None, self.lower is not None or self.upper is not None,
                 self.equals is not None, self.track is not None]
        if sum(forms) != 1:
            raise ValueError("a task has exactly one of 'within', 'lower'/'upper', 'equals', 'track'")
        return self


class MpcSolverSpec(SolverSpec):
    hot_start: Literal["solution_and_active_set", "solution", "active_set", "none"] = Field(
        "solution_and_active_set", description="what each step starts from: the previous step's solution and/or "
        "active set, shifted by one interval")


class OutputSpec(Strict):
    preview: bool = Field(True, description="write the horizon's plan on /hmt/preview")


class ScenarioBase(Strict):
    """What every scenario has: its controller (and robot) and the overrides of the controller."""

    kind: Literal["scenario"]
    name: str | None = None
    description: str | None = None
    controller: str = Field(description="a kind: mpc file relative to this file, or a shipped name")
    robot: str | None = Field(None, description="replaces the controller's robot (relative to this file)")
    overrides: dict[str, Any] = Field({}, description="dotted.key: value, applied to the controller")
    disturbances: list[Disturbance] = Field([], description="pushes, forces, measurement noise, delay "
                                            "(humoto_cli.spec.disturbances)")
    plant: dict[str, Any] = Field({}, description="dotted.key: value as --set takes them (robot.mass, "
                                  "controller.model.gravity, initial_state...): the simulated robot differs from "
                                  "the controller's model by these")
    outcome: OutcomeSpec = Field(OutcomeSpec(), description="the thresholds of fell and diverged")


def scheduled(reference, t: float) -> np.ndarray:
    """The value of a reference at ``t`` (s): a constant, or a piece-wise constant schedule
    ``[{at, value}, ...]`` (the last entry with ``at <= t``; before the first, its value)."""
    if reference and not isinstance(reference[0], (int, float)):
        value = reference[0].value
        for entry in reference:
            if entry.at <= t + 1e-12:
                value = entry.value
        return np.array(value, dtype=float)
    return np.array(reference, dtype=float)


#: the largest dense matrix one control step may build, in bytes: the condensed model of the
#: horizon, (state rows) x (decision variables) doubles.  A horizon beyond it is refused when the
#: spec is loaded, before anything is allocated: the level QPs of such a horizon cost seconds to
#: minutes per step (their factorisations grow as the cube of the variables).
STEP_MATRIX_BUDGET = 32 * 2**20


def horizon_error(doc, N: int, rows_per_interval: int, columns_per_interval: int):
    """A located diagnostic (at ``horizon.N``) when the condensed model of ``N`` intervals
    exceeds :data:`STEP_MATRIX_BUDGET`; ``None`` otherwise."""
    size = 8 * (rows_per_interval * N) * (columns_per_interval * N)
    if size <= STEP_MATRIX_BUDGET:
        return None
    largest = int((STEP_MATRIX_BUDGET / (8 * rows_per_interval * columns_per_interval)) ** 0.5)
    return doc.error(("horizon", "N"), f"N = {N} needs a condensed model of {size / 2**20:.0f} MiB per step, beyond the "
                     f"budget of {STEP_MATRIX_BUDGET / 2**20:.0f} MiB: N <= {largest}", prefer_key=False)
