"""``kind: problem``: a one-shot hierarchical least-squares problem (design.md).

Structure is checked by the pydantic models; everything that needs the whole document
(names, sizes, row counts, ``lower <= upper``, NaN) by :func:`check`, which reports every
problem it finds with its location.  :func:`compile_problem` turns a checked spec into a
:class:`~humoto_cli.core.hierarchy.Hierarchy`.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, PositiveInt, field_validator, model_validator

from ..core.hierarchy import Hierarchy
from ..core.task import Level, Task, WeightedTask
from ..errors import Diagnostic, SpecError
from ..solvers import BACKEND_NAMES, METHODS, backend_name_error
from .yaml_loader import Document

Number = float  # +-inf allowed (.inf / -.inf in YAML); NaN is rejected by check()
Bound = Union[Number, list[Number]]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class BoundsSpec(Strict):
    """Simple bounds on one variable (sparsity types I / G I)."""

    variable: str
    indices: list[int] | None = Field(None, description="indices of the variable (default: all)")
    lower: Bound = Field(-math.inf, description="a list, or a scalar that broadcasts; default -inf")
    upper: Bound = Field(math.inf, description="a list, or a scalar that broadcasts; default +inf")


class TaskSpec(Strict):
    """Rows ``lower <= A chi <= upper``: either ``bounds`` or ``terms`` (A as blocks per
    variable; absent variables are zero) with ``equals`` or ``lower``/``upper``."""

    bounds: BoundsSpec | None = None
    terms: dict[str, list[list[Number]]] | None = Field(None, description="A as one block (rows of numbers) per variable")
    equals: Bound | None = Field(None, description="A chi = b; exclusive with lower/upper")
    lower: Bound | None = None
    upper: Bound | None = None

    @model_validator(mode="after")
    def _one_form(self) -> TaskSpec:
        if (self.bounds is None) == (self.terms is None):
            raise ValueError("a task has either 'bounds' or 'terms'")
        if self.bounds is not None and (self.equals, self.lower, self.upper) != (None, None, None):
            raise ValueError("a 'bounds' task takes lower/upper inside 'bounds'")
        if self.terms is not None:
            if self.equals is not None and (self.lower is not None or self.upper is not None):
                raise ValueError("'equals' together with 'lower'/'upper': use one or the other")
            if self.equals is None and self.lower is None and self.upper is None:
                raise ValueError("a 'terms' task needs 'equals', 'lower' or 'upper'")
        return self


class WeightedEntry(Strict):
    task: str
    weight: float = Field(1.0, gt=0, allow_inf_nan=False, description="the task adds weight*||v||^2 to its level")


def _entry(value):
    return {"task": value} if isinstance(value, str) else value


Entry = Annotated[WeightedEntry, BeforeValidator(_entry, json_schema_input_type=Union[str, WeightedEntry])]


class SolverSpec(Strict):
    """The method and the backend.  ``backend`` is a native backend, ``cvxpy`` /
    ``cvxpy:SOLVER`` (any solver cvxpy knows, default CLARABEL) or ``qpsolvers:SOLVER`` (any
    solver qpsolvers knows); ``options`` are settings passed to that library's solver as
    they are (e.g. ``{eps_abs: 1e-9}`` for OSQP)."""

    method: Literal[tuple(METHODS)] = "lexicographic"  # type: ignore[valid-type]
    backend: str = Field("daqp", description=f"{' | '.join(BACKEND_NAMES)} | cvxpy[:SOLVER] | qpsolvers:SOLVER",
                         json_schema_extra={"pattern": f"^({'|'.join(BACKEND_NAMES)}|cvxpy(:.+)?|qpsolvers:.+)$"})
    options: dict[str, Union[bool, int, float, str]] | None = Field(
        None, description="settings of the cvxpy or qpsolvers solver, passed as they are")
    max_iterations: PositiveInt | None = None
    time_limit: float | None = Field(None, gt=0, description="seconds")

    @field_validator("backend")
    @classmethod
    def _known_backend(cls, name: str) -> str:
        error = backend_name_error(name)
        if error:
            raise ValueError(error)
        return name

    @model_validator(mode="after")
    def _options_for_libraries(self) -> SolverSpec:
        if self.options and self.backend.partition(":")[0] not in ("cvxpy", "qpsolvers"):
            raise ValueError(f"'options' are for the cvxpy and qpsolvers backends, not {self.backend!r}")
        return self


class ProblemSpec(Strict):
    """A hierarchical least-squares problem: variables, tasks and their priorities."""

    model_config = ConfigDict(title="hmt problem", json_schema_extra={"$id": "https://hmt.dev/schemas/problem.schema.json"})
    kind: Literal["problem"]
    name: str | None = None
    variables: dict[str, PositiveInt] = Field(description="ordered; chi is their concatenation (name: size)")
    tasks: dict[str, TaskSpec]
    hierarchy: list[list[Entry]] = Field(description="levels, highest priority first")
    solver: SolverSpec = SolverSpec()


# -- semantic checks -----------------------------------------------------------------------
def _vector(value, size: int, what: str) -> tuple[np.ndarray | None, str | None]:
    if isinstance(value, list):
        if len(value) != size:
            return None, f"expected {size} values ({what}), got {len(value)}"
        return np.array(value, dtype=float), None
    return np.full(size, float(value)), None


def _nan_paths(value, path: tuple) -> list[tuple]:
    if isinstance(value, float) and math.isnan(value):
        return [path]
    if isinstance(value, list):
        return [p for i, v in enumerate(value) for p in _nan_paths(v, path + (i,))]
    return []


def check(spec: ProblemSpec, doc: Document) -> None:
    """Raise :class:`SpecError` with every problem of ``spec`` that its model cannot see."""
    errs: list[Diagnostic] = []
    sizes = spec.variables
    for name, t in spec.tasks.items():
        base = ("tasks", name)
        for fld in ("equals", "lower", "upper"):
            for p in _nan_paths(getattr(t, fld), base + (fld,)):
                errs.append(doc.error(p, "NaN is not allowed", prefer_key=False))
        if t.bounds is not None:
            b, bp = t.bounds, base + ("bounds",)
            for fld in ("lower", "upper"):
                for p in _nan_paths(getattr(b, fld), bp + (fld,)):
                    errs.append(doc.error(p, "NaN is not allowed", prefer_key=False))
            if b.variable not in sizes:
                errs.append(doc.error(bp + ("variable",), f"unknown variable '{b.variable}' (variables: {', '.join(sizes)})", prefer_key=False))
                continue
            size = sizes[b.variable]
            idx = list(range(size)) if b.indices is None else b.indices
            seen: set[int] = set()
            for i, j in enumerate(idx):
                if not 0 <= j < size:
                    errs.append(doc.error(bp + ("indices", i), f"index {j} is out of range for '{b.variable}' of size {size}", prefer_key=False))
                elif j in seen:
                    errs.append(doc.error(bp + ("indices", i), f"index {j} is repeated", prefer_key=False))
                seen.add(j)
            _check_bounds(doc, errs, bp, b.lower, b.upper, len(idx), f"{len(idx)} indices")
            continue
        rows = None
        for var, block in t.terms.items():
            tp = base + ("terms", var)
            if var not in sizes:
                errs.append(doc.error(tp, f"unknown variable '{var}' (variables: {', '.join(sizes)})"))
                continue
            if not block:
                errs.append(doc.error(tp, "a block needs at least one row"))
                continue
            for p in _nan_paths(block, tp):
                errs.append(doc.error(p, "NaN is not allowed", prefer_key=False))
            for i, row in enumerate(block):
                if len(row) != len(block[0]):
                    errs.append(doc.error(tp + (i,), f"row {i} has {len(row)} values, row 0 has {len(block[0])}", prefer_key=False))
            if len(block[0]) != sizes[var]:
                errs.append(doc.error(tp, f"expected {sizes[var]} columns ('{var}' has size {sizes[var]}), got {len(block[0])}"))
            if rows is None:
                rows = (len(block), var)
            elif len(block) != rows[0]:
                errs.append(doc.error(tp, f"has {len(block)} rows, the block of '{rows[1]}' has {rows[0]}"))
        if rows is None:
            continue
        what = f"A has {rows[0]} rows"
        if t.equals is not None:
            _, msg = _vector(t.equals, rows[0], what)
            if msg:
                errs.append(doc.error(base + ("equals",), msg))
        else:
            _check_bounds(doc, errs, base, t.lower, t.upper, rows[0], what)
    check_hierarchy(spec, doc, errs)
    if errs:
        raise SpecError(errs)


def _check_bounds(doc, errs, base, lower, upper, size, what) -> None:
    lo, msg_lo = _vector(-math.inf if lower is None else lower, size, what)
    hi, msg_hi = _vector(math.inf if upper is None else upper, size, what)
    for fld, msg in (("lower", msg_lo), ("upper", msg_hi)):
        if msg:
            errs.append(doc.error(base + (fld,), msg))
    if lo is None or hi is None:
        return
    for i in np.flatnonzero(lo > hi):
        path = base + ("lower", int(i)) if isinstance(lower, list) else base + ("lower",)
        errs.append(doc.error(path, f"lower {lo[i]:g} > upper {hi[i]:g} (row {i})", prefer_key=False))
    if np.any(lo == math.inf):
        errs.append(doc.error(base + ("lower",), "a lower bound of +inf can never hold", prefer_key=False))
    if np.any(hi == -math.inf):
        errs.append(doc.error(base + ("upper",), "an upper bound of -inf can never hold", prefer_key=False))


def check_hierarchy(spec: ProblemSpec, doc: Document, errs: list[Diagnostic]) -> None:
    """Levels, task names and the solver method of a spec with ``tasks``, ``hierarchy`` and
    ``solver`` (a problem or a controller)."""
    if not spec.hierarchy:
        errs.append(doc.error(("hierarchy",), "the hierarchy needs at least one level", prefer_key=False))
    used: dict[str, str] = {}
    for i, level in enumerate(spec.hierarchy):
        if not level:
            errs.append(doc.error(("hierarchy", i), "empty level: a level needs at least one task", prefer_key=False))
        for j, entry in enumerate(level):
            here = ("hierarchy", i, j)
            if entry.task not in spec.tasks:
                errs.append(doc.error(here, f"unknown task '{entry.task}' (tasks: {', '.join(spec.tasks)})", prefer_key=False))
            elif entry.task in used:
                errs.append(doc.error(here, f"task '{entry.task}' is used twice (first at {used[entry.task]})", prefer_key=False))
            else:
                used[entry.task] = f"hierarchy[{i}][{j}]"
    if spec.solver.method == "qp" and len(spec.hierarchy) != 2:
        errs.append(doc.error(("solver", "method"), f"method 'qp' needs exactly two levels, the hierarchy has {len(spec.hierarchy)}", prefer_key=False))


# -- compilation ---------------------------------------------------------------------------
def compile_problem(spec: ProblemSpec) -> Hierarchy:
    """The hierarchy of a checked spec.  Sparsity and bound types follow from the rows."""
    offsets, n = {}, 0
    for name, size in spec.variables.items():
        offsets[name] = n
        n += size
    tasks = {}
    for name, t in spec.tasks.items():
        if t.bounds is not None:
            b = t.bounds
            idx = list(range(spec.variables[b.variable])) if b.indices is None else b.indices
            tasks[name] = Task.bounds(name, n, np.array(idx, dtype=int) + offsets[b.variable], b.lower, b.upper)
            continue
        m = len(next(iter(t.terms.values())))
        A = np.zeros((m, n))
        for var, block in t.terms.items():
            A[:, offsets[var]:offsets[var] + spec.variables[var]] = np.array(block, dtype=float)
        if t.equals is not None:
            tasks[name] = Task.equality(name, A, _vector(t.equals, m, "")[0])
        else:
            tasks[name] = Task(name, A, -math.inf if t.lower is None else _vector(t.lower, m, "")[0],
                               math.inf if t.upper is None else _vector(t.upper, m, "")[0])
    levels = [Level(tuple(WeightedTask(tasks[e.task], e.weight) for e in level)) for level in spec.hierarchy]
    return Hierarchy(dict(spec.variables), levels)
