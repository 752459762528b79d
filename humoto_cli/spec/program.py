"""A compiled controller: the tasks of a ``kind: mpc`` spec as functions of one control
step's named expressions, and the hierarchy they form.

A task's rows are ``gain * (lower - m) <= gain * M chi <= gain * (upper - m)`` for an
expression ``M chi + m``: bounds (a region of the model or numbers) or an equality with a
target (``equals`` / ``track``).  The gain scales the rows, so the squared norm of the task's
violation is weighted by gain²; a hierarchy entry's ``weight`` multiplies that again.
Targets and bounds are a number (every row), one value per component of a period (an
``[x, y]`` pair on [x, y] rows) or one value per row.

A step (any family's, see :class:`humoto_cli.families.base.Step`) offers ``expressions``
(name -> :class:`Affine`), ``regions`` (name -> per-row lower and upper bounds),
``references`` (name -> per-row values), ``variables`` (name -> size, in the order of the
decision vector) and, if it likes, ``fresh`` (a set of the expressions whose matrices it makes
anew at every step: see :mod:`.structure`).  Compiling checks the names against the model's :class:`Catalog`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..core.hierarchy import Hierarchy
from ..core.task import Task
from ..errors import Diagnostic, SpecError
from ..mpc.affine import Affine, Layout
from .expressions import ExpressionError, Node, evaluate, names, parse
from .problem import check_hierarchy
from .structure import Structures, TaskRows
from .yaml_loader import Document, Mark, format_path


@dataclass(frozen=True)
class SolverSettings:
    """How every control step is solved: method, backend, early termination (iterations per
    backend call, seconds per solve) and what it starts from (``solution_and_active_set``,
    ``solution``, ``active_set`` or ``none``: the previous step's answer shifted by one
    control period)."""

    method: str = "lexicographic"
    backend: str = "daqp"
    max_iterations: int | None = None
    time_limit: float | None = None
    hot_start: str = "solution_and_active_set"
    options: dict | None = None  # the library solver's own settings (backends cvxpy, qpsolvers:NAME)

    @classmethod
    def of(cls, spec) -> SolverSettings:
        """From a controller's ``solver`` spec."""
        return cls(spec.method, spec.backend, spec.max_iterations, spec.time_limit, spec.hot_start, spec.options)


@dataclass(frozen=True)
class Catalog:
    """What a model offers the tasks of a controller: name -> meaning."""

    expressions: dict[str, str]
    regions: dict[str, str]
    references: dict[str, str]


@dataclass(frozen=True)
class TaskProgram:
    name: str
    expression: Node
    kind: str  # "within" | "bounds" | "target"
    gain: float
    region: str | None = None
    lower: object = None
    upper: object = None
    target: object = None  # number, list, or a reference name

    def rows(self, step, e: Affine) -> Task:
        """The task on the expression ``e`` (this task's expression evaluated on ``step``)."""
        lo, hi = TaskRows(self, e).bounds(step)
        g = self.gain
        return Task(self.name, g * e.M, g * (lo - e.m), g * (hi - e.m))


class StepExpressions:
    """The model's expressions of one step and the spec's own, each evaluated once."""

    def __init__(self, model: Mapping[str, Affine], definitions: dict[str, Node]) -> None:
        self.model, self.definitions = model, definitions
        self.cache: dict[str, Affine] = {}

    def __call__(self, name: str) -> Affine:
        if name in self.model:
            return self.model[name]
        made = self.cache.get(name)
        if made is None:
            made = self.cache[name] = evaluate(self.definitions[name], self)
        return made


@dataclass(frozen=True)
class Program:
    """The spec's expressions, tasks and levels ``[(task, weight), ...]``.

    A step's hierarchy is made from a :class:`~.structure.Structure` compiled for the shape
    of the step (the matrices ``M`` of its tasks, their rows, levels and index maps) and
    kept while the model's expressions keep their matrices (:mod:`.structure`): such a
    step only writes its numbers (offsets, bounds, targets) into fresh row vectors."""

    definitions: dict[str, Node]
    tasks: dict[str, TaskProgram]
    levels: list[list[tuple[str, float]]]
    structures: Structures = field(default_factory=Structures, compare=False, repr=False)

    def hierarchy(self, step) -> tuple[Hierarchy, dict[str, Layout]]:
        """The hierarchy of one step and the layout of each task's rows (for shifting).
        Raises ``ValueError`` for ill-defined rows (non-finite entries, NaN bounds, a lower
        bound above its upper bound), naming the task."""
        return self.structures.hierarchy(self, step)


# -- compiling a controller's expressions and tasks ------------------------------------------
def _parse(doc: Document, path: tuple, text: str, errs: list[Diagnostic]) -> Node | None:
    try:
        return parse(text)
    except ExpressionError as exc:
        m = doc.mark(path, prefer_key=False)
        # the column inside a plain one-line value; quoted values shift by their quote
        errs.append(Diagnostic(Mark(m.source, m.line, m.column + exc.column - 1), format_path(path), str(exc)))
        return None


def compile_program(c, doc: Document, catalog: Catalog) -> Program:
    """The program of a validated controller spec ``c`` (expressions, tasks, hierarchy)
    against the ``catalog`` of its model; every error located in ``doc``."""
    errs: list[Diagnostic] = []
    definitions: dict[str, Node] = {}
    for name, text in c.expressions.items():
        path = ("expressions", name)
        if name in catalog.expressions:
            errs.append(doc.error(path, f"'{name}' is an expression of the model already"))
            continue
        node = _parse(doc, path, text, errs)
        if node is not None:
            definitions[name] = node
    known = set(catalog.expressions) | set(definitions)
    for name, node in definitions.items():
        for ref in names(node):
            if ref.name not in known:
                errs.append(doc.error(("expressions", name), f"unknown expression '{ref.name}' (known: {', '.join(sorted(known))})", prefer_key=False))
    _check_cycles(definitions, doc, errs)
    tasks: dict[str, TaskProgram] = {}
    for name, t in c.tasks.items():
        base = ("tasks", name)
        node = _parse(doc, base + ("expression",), t.expression, errs)
        if node is None:
            continue
        bad = [r.name for r in names(node) if r.name not in known]
        if bad:
            errs.append(doc.error(base + ("expression",), f"unknown expression '{bad[0]}' (known: {', '.join(sorted(known))})", prefer_key=False))
            continue
        if t.within is not None:
            if t.within not in catalog.regions:
                errs.append(doc.error(base + ("within",), f"unknown region '{t.within}' (regions: {', '.join(catalog.regions)})", prefer_key=False))
                continue
            tasks[name] = TaskProgram(name, node, "within", t.gain, region=t.within)
        elif t.lower is not None or t.upper is not None:
            tasks[name] = TaskProgram(name, node, "bounds", t.gain, lower=t.lower, upper=t.upper)
        else:
            target, key = (t.equals, "equals") if t.equals is not None else (t.track, "track")
            if isinstance(target, str) and target not in catalog.references:
                errs.append(doc.error(base + (key,), f"unknown reference '{target}' (references: {', '.join(catalog.references)})", prefer_key=False))
                continue
            tasks[name] = TaskProgram(name, node, "target", t.gain, target=target)
    check_hierarchy(c, doc, errs)
    if errs:
        raise SpecError(errs)
    levels = [[(e.task, e.weight) for e in level] for level in c.hierarchy]
    used = {e for lv in levels for e, _ in lv}
    return Program(definitions, {k: v for k, v in tasks.items() if k in used}, levels)


def check_task_rows(program: Program, step, doc: Document) -> None:
    """Build every task of ``program`` on one formed ``step``, so that size mismatches of
    targets, bounds and regions, selections out of range and unknown components are reported
    at their tasks before anything runs."""
    lookup = StepExpressions(step.expressions, program.definitions)
    errs = []
    for name, t in program.tasks.items():
        try:
            with np.errstate(all="ignore"):
                t.rows(step, evaluate(t.expression, lookup))
        except ValueError as exc:
            errs.append(doc.error(("tasks", name), str(exc)))
    if errs:
        raise SpecError(errs)


def _check_cycles(definitions: dict[str, Node], doc: Document, errs: list[Diagnostic]) -> None:
    state: dict[str, int] = {}

    def visit(name: str) -> bool:
        if state.get(name) == 1:
            return True
        if state.get(name) == 2 or name not in definitions:
            return False
        state[name] = 1
        cyclic = any(visit(r.name) for r in names(definitions[name]))
        state[name] = 2
        return cyclic

    for name in definitions:
        state.clear()
        if visit(name):
            errs.append(doc.error(("expressions", name), f"expression '{name}' refers to itself", prefer_key=False))
