"""The ``kind: sweep`` spec: a scenario, the parameters swept over (their Cartesian product),
optional Monte-Carlo samples, the metrics kept and the output table.

    kind: sweep
    name: push_recovery
    scenario: wpg04/push_recovery            # a shipped name, or a file relative to this spec
    set:                                     # optional: the same in every run (any YAML value)
      duration: 4.0
    parameters:                              # dotted keys exactly as `--set` takes them
      disturbances.0.push.velocity.1: {linspace: [0.0, 0.45, 10]}
      disturbances.0.push.at: [1.5, 1.7, 1.9]
      controller: [wpg04/controller, wpg04/controller_fixed_footsteps]
    samples:                                 # optional: every combination runs `count` times
      count: 20
      seed: 1
      seed_key: noise.seed                   # optional: receives each sample's seed
      distributions:
        plant.robot.mass: {normal: {mean: 28, std: 2}}
    metrics: [max_cop_margin, steps]         # default: all
    output: push_recovery.parquet            # relative to the current directory
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import AfterValidator, BaseModel, ConfigDict, Discriminator, Field, Tag, model_validator

from ..errors import SpecError
from ..paths import resolve_spec
from ..spec.validation import validate
from ..spec.yaml_loader import Document, load_file
from .run import METRICS

#: columns every table has besides the parameters and the metrics (a parameter may not be named so)
RESERVED = ("outcome", "message", "seed", "wall_s")

Value = Union[bool, int, float, str]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


def _whole_count(span: list[float]) -> list[float]:
    if span[2] != int(span[2]) or span[2] < 1:
        raise ValueError("expected [a, b, n] with n a whole number >= 1")
    return span


Span = Annotated[list[float], Field(min_length=3, max_length=3, description="[a, b, n]"), AfterValidator(_whole_count)]


class Linspace(_Strict):
    """``{linspace: [a, b, n]}``: n values from a to b, evenly spaced (both ends included)."""

    linspace: Span


class Logspace(_Strict):
    """``{logspace: [a, b, n]}``: n values from a to b (both > 0), evenly spaced on a log scale."""

    logspace: Span

    @model_validator(mode="after")
    def _positive(self):
        if self.logspace[0] <= 0 or self.logspace[1] <= 0:
            raise ValueError("logspace ends must be > 0 (the values run from a to b, not from 10^a)")
        return self


def _values_kind(value: Any) -> str | None:
    if isinstance(value, dict):
        return next((k for k in ("linspace", "logspace") if k in value), None)
    return "list" if isinstance(value, list) else None


ParameterValues = Annotated[
    Union[Annotated[list[Value], Tag("list")], Annotated[Linspace, Tag("linspace")], Annotated[Logspace, Tag("logspace")]],
    Discriminator(_values_kind, custom_error_type="parameter_values",
                  custom_error_message="expected a list of values, {linspace: [a, b, n]} or {logspace: [a, b, n]}")]


class Normal(_Strict):
    mean: float
    std: float = Field(ge=0.0)


class Uniform(_Strict):
    low: float
    high: float

    @model_validator(mode="after")
    def _ordered(self):
        if self.high < self.low:
            raise ValueError("uniform needs low <= high")
        return self


class Distribution(_Strict):
    """Exactly one of ``{normal: {mean, std}}`` and ``{uniform: {low, high}}``."""

    normal: Optional[Normal] = None
    uniform: Optional[Uniform] = None

    @model_validator(mode="after")
    def _one(self):
        if (self.normal is None) == (self.uniform is None):
            raise ValueError("expected exactly one of 'normal' and 'uniform'")
        return self


class Samples(_Strict):
    """Monte Carlo: every combination of the parameters runs ``count`` times; sample i draws
    its values from its own seed (derived from ``seed``), the same at every combination."""

    count: int = Field(ge=1)
    seed: int = Field(0, ge=0)
    seed_key: Optional[str] = Field(None, description="a dotted key set to each sample's seed (e.g. a noise seed)")
    distributions: dict[str, Distribution] = Field(default_factory=dict)


class SweepSpec(_Strict):
    kind: Literal["sweep"]
    name: Optional[str] = None
    scenario: str = Field(description="a shipped scenario name, or a kind: scenario file relative to this spec")
    set_: dict[str, Any] = Field(default_factory=dict, alias="set",
                                 description="dotted keys as --set takes them -> the value of every run (any YAML value)")
    parameters: dict[str, ParameterValues] = Field(
        default_factory=dict, description="dotted keys as --set takes them; a list of values, linspace or logspace")
    samples: Optional[Samples] = None
    metrics: list[Literal[METRICS]] = Field(default_factory=lambda: list(METRICS))  # type: ignore[valid-type]
    output: Optional[str] = Field(None, description="the Parquet table, relative to the current directory (default: NAME.parquet)")


def load_sweep(path: str | Path) -> tuple[SweepSpec, Document]:
    """Read and validate a sweep spec (raises :class:`SpecError` with located messages)."""
    doc = load_file(path)
    if not isinstance(doc.data, dict) or doc.data.get("kind") != "sweep":
        got = doc.data.get("kind") if isinstance(doc.data, dict) else None
        raise SpecError([doc.error(("kind",), f"expected kind: sweep, got {got!r}", prefer_key=False)])
    spec = validate(SweepSpec, doc)
    _check(spec, doc)
    return spec, doc


def _check(spec: SweepSpec, doc: Document) -> None:
    errors = []
    sampled = dict(spec.samples.distributions) if spec.samples else {}
    if spec.samples and spec.samples.seed_key:
        sampled[spec.samples.seed_key] = None
    for key, values in spec.parameters.items():
        if key in RESERVED or key in METRICS:
            errors.append(doc.error(("parameters", key), f"'{key}' names a column of the results table: it cannot be a parameter"))
        elif key in sampled:
            errors.append(doc.error(("parameters", key), "this key is also sampled (samples)"))
        elif isinstance(values, list):
            if len(values) == 0:
                errors.append(doc.error(("parameters", key), "expected at least one value", prefer_key=False))
            elif len({isinstance(v, str) for v in values}) > 1 or len({isinstance(v, bool) for v in values}) > 1:
                errors.append(doc.error(("parameters", key), "the values of one parameter must be all numbers, all names or all booleans",
                                        prefer_key=False))
            elif len(set(values)) < len(values):
                errors.append(doc.error(("parameters", key), "a value appears twice", prefer_key=False))
    for key in spec.set_:
        if key in spec.parameters or key in sampled:
            errors.append(doc.error(("set", key), "this key is also swept (parameters or samples)"))
    for key in sampled:
        if key in RESERVED or key in METRICS:
            errors.append(doc.error(("samples",), f"'{key}' names a column of the results table: it cannot be sampled"))
    if not spec.parameters and spec.samples is None:
        errors.append(doc.error((), "a sweep needs parameters or samples"))
    if spec.metrics and len(set(spec.metrics)) < len(spec.metrics):
        errors.append(doc.error(("metrics",), "a metric appears twice", prefer_key=False))
    if errors:
        raise SpecError(errors)


def scenario_source(spec: SweepSpec, doc: Document) -> str:
    """What the workers load: a file next to the spec as an absolute path, else the shipped
    name (which every worker with hmt installed resolves itself)."""
    here = Path(doc.source).resolve().parent / spec.scenario
    if here.is_file():
        return str(here)
    if resolve_spec(spec.scenario) is None:
        raise SpecError([doc.error(("scenario",), f"no such file or shipped scenario: {spec.scenario} (relative to "
                                   f"{Path(doc.source).parent}; see `hmt list`)", prefer_key=False)])
    return spec.scenario
