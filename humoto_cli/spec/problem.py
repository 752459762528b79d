"""``kind: problem``: a one-shot hierarchical least-squares problem (design.md).

Structure is checked by the pydantic models; everything that needs the whole document
(names, sizes, row counts, ``lower <= upper``, NaN, infinite targets and coefficients,
numbers that overflow once squared) by :func:`check`, which reports every problem it finds
with its location, after checking the sizes against :data:`MEMORY_BUDGET` so that nothing is
allocated for a problem too large.  :func:`compile_problem` turns a checked spec into a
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
#: The most memory that the arrays of a ``kind: problem`` may need, as :func:`estimated_bytes`
#: counts them from the sizes alone, before anything is allocated.  The core stores every
#: task's matrix dense (m x n, simple bounds too) and the solvers build dense level QPs, so
#: 10^7 bounded variables would need petabytes; 1 GiB fits any machine that runs hmt and is far
#: above the problems written as YAML (a dense problem of 1,000 variables and rows needs 70 MB).
MEMORY_BUDGET = 2**30

#: The largest ``2 w m x^2`` allowed for a number ``x`` of A, a target or a finite bound of a
#: task of ``m`` rows and weight ``w``: the level QPs form ``H = 2 A'WA`` and objectives
#: ``w v^2``, whose entries reach that size.  1e300 stays a factor 1e8 below the largest
#: double (1.8e308): room for the backends' sums and products before they overflow.
MAX_SCALED = 1e300

_INFINITE = {"coefficient": "an infinite coefficient is not allowed (A must be finite)",
             "target": "an infinite target can never be reached"}


def _vector(value, size: int, what: str) -> tuple[np.ndarray | None, str | None]:
    if isinstance(value, list):
        if len(value) != size:
            return None, f"expected {size} values ({what}), got {len(value)}"
        return np.array(value, dtype=float), None
    return np.full(size, float(value)), None


def _entries(value, path: tuple):
    """``(path, number)`` of a number, or of every number in nested lists."""
    if isinstance(value, list):
        for i, v in enumerate(value):
            yield from _entries(v, path + (i,))
    elif isinstance(value, float):
        yield path, value


def _number_errors(doc: Document, value, path: tuple, role: str, rows: int, weight: float) -> list[Diagnostic]:
    """NaN anywhere; infinities where ``role`` (``coefficient``, ``target`` or ``bound``)
    forbids them; finite numbers too large for a task of ``rows`` rows and ``weight`` (see
    :data:`MAX_SCALED`)."""
    limit = math.sqrt(MAX_SCALED / (2.0 * weight * max(rows, 1)))
    errs = []
    for p, x in _entries(value, path):
        if math.isnan(x):
            msg = "NaN is not allowed"
        elif math.isinf(x):
            if role == "bound":
                continue
            msg = _INFINITE[role]
        elif abs(x) > limit:
            msg = (f"{x:g} overflows once squared: a task of {rows} rows with weight {weight:g} takes numbers up to "
                   f"{limit:.3g} (2 weight rows x^2 <= {MAX_SCALED:g}, humoto_cli.spec.problem.MAX_SCALED)")
        else:
            continue
        errs.append(doc.error(p, msg, prefer_key=False))
    return errs


def _task_rows(spec: ProblemSpec, t: TaskSpec) -> int:
    """The rows of task ``t`` as written (0 where its variable is unknown or it has no terms)."""
    if t.bounds is not None:
        return spec.variables.get(t.bounds.variable, 0) if t.bounds.indices is None else len(t.bounds.indices)
    return len(next(iter(t.terms.values()), []))


def estimated_bytes(spec: ProblemSpec) -> int:
    """An upper estimate of the bytes of the dense float arrays that compiling and solving
    ``spec`` builds, from its sizes alone (n columns, M rows in all, M_k in the widest level):
    the tasks' matrices (M n, and a copy of the largest while it is made), the levels'
    stacked rows (M n), the widest level QP (its Hessian (n + M_k)^2 with a slack per row,
    its constraints (M + n)(n + M_k): rows retained from the levels above and bounds as
    rows) and the null-space bases (2 n^2)."""
    n = sum(spec.variables.values())
    rows = [_task_rows(spec, t) for t in spec.tasks.values()]
    by_name = dict(zip(spec.tasks, rows))
    widest = max((sum(by_name.get(e.task, 0) for e in level) for level in spec.hierarchy), default=0)
    total = sum(rows)
    return 8 * (2 * total * n + max(rows, default=0) * n + (n + widest) ** 2 + (total + n) * (n + widest) + 2 * n * n)


def _decimal_exponent(n: int) -> int:
    """About ``log10(n)`` of a positive integer of any length."""
    return int(n.bit_length() * math.log10(2))


def _count(n: int) -> str:
    """``n`` with thousands separators, or its order of magnitude when that is all that reads."""
    return f"{n:,}" if n < 10**15 else f"~10^{_decimal_exponent(n)}"


def _size(nbytes: int) -> str:
    """``nbytes`` in binary units (``728 TiB``), or its order of magnitude beyond them."""
    units = ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB", "ZiB", "YiB")
    if nbytes >= 1024 ** len(units):
        return f"10^{_decimal_exponent(nbytes)} B"
    k = 0
    while nbytes >= 1024 ** (k + 1):
        k += 1
    return f"{nbytes / 1024**k:.3g} {units[k]}"


def check_budget(spec: ProblemSpec, doc: Document) -> None:
    """Raise :class:`SpecError` when the arrays of ``spec`` would exceed :data:`MEMORY_BUDGET`,
    located at the size of its largest variable, or at its task with the most rows when
    those dominate."""
    need = estimated_bytes(spec)
    if need <= MEMORY_BUDGET:
        return
    rows = {name: _task_rows(spec, t) for name, t in spec.tasks.items()}
    var = max(spec.variables, key=spec.variables.get, default=None)
    task = max(rows, key=rows.get, default=None)
    if var is not None and (task is None or spec.variables[var] >= rows[task]):
        path, what = ("variables", var), f"'{var}' of size {_count(spec.variables[var])}"
    else:
        path, what = ("tasks", task), f"task '{task}' of {_count(rows[task])} rows"
    raise SpecError([doc.error(path, f"the problem is too large: with {what} its arrays need about {_size(need)}, more "
                               f"than the memory budget of {_size(MEMORY_BUDGET)} (humoto_cli.spec.problem.MEMORY_BUDGET)",
                               prefer_key=path[0] == "tasks")])


def check(spec: ProblemSpec, doc: Document) -> None:
    """Raise :class:`SpecError` with every problem of ``spec`` that its model cannot see;
    sizes first, so that nothing is allocated for a problem beyond the memory budget."""
    check_budget(spec, doc)
    errs: list[Diagnostic] = []
    weights = {e.task: e.weight for level in spec.hierarchy for e in level}
    for name, t in spec.tasks.items():
        base, rows, weight = ("tasks", name), _task_rows(spec, t), weights.get(name, 1.0)
        if t.bounds is not None:
            _check_bounds_task(spec, doc, errs, base, t.bounds, rows, weight)
        else:
            _check_terms_task(spec, doc, errs, base, t, rows, weight)
    check_hierarchy(spec, doc, errs)
    if errs:
        raise SpecError(errs)


def _check_bounds_task(spec: ProblemSpec, doc: Document, errs: list[Diagnostic], base: tuple, b: BoundsSpec,
                       rows: int, weight: float) -> None:
    bp = base + ("bounds",)
    for fld in ("lower", "upper"):
        errs.extend(_number_errors(doc, getattr(b, fld), bp + (fld,), "bound", rows, weight))
    sizes = spec.variables
    if b.variable not in sizes:
        errs.append(doc.error(bp + ("variable",), f"unknown variable '{b.variable}' (variables: {', '.join(sizes)})", prefer_key=False))
        return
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


def _check_terms_task(spec: ProblemSpec, doc: Document, errs: list[Diagnostic], base: tuple, t: TaskSpec,
                      rows: int, weight: float) -> None:
    for fld, role in (("equals", "target"), ("lower", "bound"), ("upper", "bound")):
        errs.extend(_number_errors(doc, getattr(t, fld), base + (fld,), role, rows, weight))
    if not t.terms:
        errs.append(doc.error(base + ("terms",), "a 'terms' task needs at least one block (a variable and its rows of A)"))
        return
    sizes = spec.variables
    first = None
    for var, block in t.terms.items():
        tp = base + ("terms", var)
        if var not in sizes:
            errs.append(doc.error(tp, f"unknown variable '{var}' (variables: {', '.join(sizes)})"))
            continue
        if not block:
            errs.append(doc.error(tp, "a block needs at least one row"))
            continue
        errs.extend(_number_errors(doc, block, tp, "coefficient", rows, weight))
        for i, row in enumerate(block):
            if len(row) != len(block[0]):
                errs.append(doc.error(tp + (i,), f"row {i} has {len(row)} values, row 0 has {len(block[0])}", prefer_key=False))
        if len(block[0]) != sizes[var]:
            errs.append(doc.error(tp, f"expected {sizes[var]} columns ('{var}' has size {sizes[var]}), got {len(block[0])}"))
        if first is None:
            first = (len(block), var)
        elif len(block) != first[0]:
            errs.append(doc.error(tp, f"has {len(block)} rows, the block of '{first[1]}' has {first[0]}"))
    if first is None:
        return
    what = f"A has {first[0]} rows"
    if t.equals is not None:
        _, msg = _vector(t.equals, first[0], what)
        if msg:
            errs.append(doc.error(base + ("equals",), msg))
    else:
        _check_bounds(doc, errs, base, t.lower, t.upper, first[0], what)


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
