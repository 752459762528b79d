"""The linear family's spec kinds: ``kind: mpc`` with ``model.type: linear`` (a linear system
written in YAML) and its ``kind: scenario`` (the initial state, references, the duration).

The model names its states, controls and optional outputs; each is a size or a list of
component names (``position: [x, y]`` has two rows per sampling interval, selected in
expressions by ``position.x``).  The state vector ``x`` is the concatenation of the states
in the order written, likewise the controls ``u`` and the outputs ``y``.  The dynamics are
continuous, ``ẋ = A_c x + B_c u`` (discretised exactly by a zero-order hold), or discrete at
the horizon's T, ``x⁺ = A x + B u``; the outputs are ``y = C x + D u`` (D defaults to 0).
Units: SI, seconds; durations are whole milliseconds.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import ConfigDict, Field, PositiveInt

from ...spec.mpc import Duration, MpcSolverSpec, MpcTaskSpec, OutputSpec, ScenarioBase
from ...spec.problem import Entry, Strict

#: a name the expression grammar can write
Name = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Matrix = Annotated[list[Annotated[list[Finite], Field(min_length=1)]], Field(min_length=1, description="rows of numbers")]
#: a signal: its size, or the names of its components (the size is their number)
SignalSpec = Union[PositiveInt, Annotated[list[Name], Field(min_length=1)]]
Vector = Union[Finite, list[Finite]]


class LinearModelSpec(Strict):
    type: Literal["linear"]
    states: dict[Name, SignalSpec] = Field(min_length=1, description="name -> size or component names; x stacks them in order")
    controls: dict[Name, SignalSpec] = Field(min_length=1, description="name -> size or component names; u stacks them in order")
    outputs: dict[Name, SignalSpec] = Field({}, description="name -> size or component names; y = C x + D u stacks them")
    A_c: Matrix | None = Field(None, description="continuous dynamics ẋ = A_c x + B_c u (n × n), discretised by a zero-order hold")
    B_c: Matrix | None = Field(None, description="n × m")
    A: Matrix | None = Field(None, description="discrete dynamics x(t + T) = A x(t) + B u(t) at the horizon's T (n × n)")
    B: Matrix | None = Field(None, description="n × m")
    C: Matrix | None = Field(None, description="outputs y = C x + D u (p × n); needed with outputs")
    D: Matrix | None = Field(None, description="p × m; default 0")


class LinearHorizonSpec(Strict):
    N: PositiveInt = Field(description="number of sampling intervals")
    T: Duration = Field(description="sampling interval (s)")
    T_s: Duration | None = Field(None, description="control period (s) of the closed loop; default T; T must be a multiple of it")


class RegionSpec(Strict):
    """A box ``lower <= rows <= upper`` of one period (one value per component, or a number
    for a one-row period), the same at every sampling interval."""

    lower: Vector = Field(description="-.inf: unbounded")
    upper: Vector = Field(description=".inf: unbounded")


class LinearMpcSpec(Strict):
    model_config = ConfigDict(title="hmt mpc (linear)", json_schema_extra={"$id": "https://hmt.dev/schemas/linear-mpc.schema.json"})
    kind: Literal["mpc"]
    name: str | None = None
    horizon: LinearHorizonSpec
    model: LinearModelSpec
    regions: dict[Name, RegionSpec] = Field({}, description="name -> a box per period, for tasks 'within' it")
    expressions: dict[str, str] = Field({}, description="name -> affine expression of the model's signals")
    tasks: dict[str, MpcTaskSpec]
    hierarchy: list[list[Entry]] = Field(description="levels, highest priority first")
    solver: MpcSolverSpec = MpcSolverSpec()


class ScheduledVector(Strict):
    at: Annotated[float, Field(ge=0, allow_inf_nan=False, description="from this time on (s)")]
    value: list[Finite] = Field(min_length=1)


#: a constant, or a piece-wise constant schedule ``[{at: 0, value: [..]}, {at: 2, value: [..]}]``
Reference = Union[Finite, Annotated[list[Finite], Field(min_length=1)], Annotated[list[ScheduledVector], Field(min_length=1)]]


class LinearScenarioSpec(ScenarioBase):
    model_config = ConfigDict(title="hmt scenario (linear)",
                              json_schema_extra={"$id": "https://hmt.dev/schemas/linear-scenario.schema.json"})
    initial_state: dict[Name, Vector] = Field({}, description="state name -> its values at t = 0 (a number: every component); "
                                              "a state not named starts at 0")
    references: dict[Name, Reference] = Field({}, description="name -> a constant or a schedule; at every step the value at "
                                              "the end of each sampling interval, for tasks that 'track' or 'equal' it")
    duration: Duration = Field(description="s; the run makes ceil(duration / T_s) control steps")
    output: OutputSpec = OutputSpec()
