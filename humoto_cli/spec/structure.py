"""A program's steps compiled once per structure: the hierarchy of a step is its *structure*
(the matrices ``M`` of its tasks, their rows, levels and weights, the layouts of their rows)
and its *numbers* (the offsets ``m`` of the expressions, the regions and the references).

A model keeps the structure of a step by giving an expression the same read-only matrix
object ``M`` while its shape repeats (the walking model: one per pattern of interval
lengths, footsteps and support yaws).  The first step of a structure compiles it: every
task's expression is evaluated on the model's expressions (the *leaves*), its rows
``gain * M`` stacked per level, checked once (finite entries, the widths of the variables,
no task twice), and the map from the leaves' offsets to each task's offset is kept as a
small tree of row selections, scalings, negations and sums (the same floating-point
operations as :class:`~humoto_cli.mpc.affine.Affine`, so the numbers are the same).  Every
later step of that structure writes only its numbers: per level
``lower = gain * (lo - m)``, ``upper = gain * (hi - m)`` over the stacked rows, and one
cheap check per level (no NaN, ``lower <= upper``, no lower bound of ``+inf`` nor upper of
``-inf``); an ill-defined row is then reported by :class:`~humoto_cli.core.task.Task`'s own
validation, naming the task, as without a structure.

The key of a structure is the identity of the leaves' matrices and layouts; the structure
holds them, so that no other array can take their ``id`` while it is kept (at most
:data:`KEPT` structures, the least recently used dropped).  A leaf whose matrix is writeable
could change in place: such a step is compiled for itself and not kept.
"""

from __future__ import annotations

from collections import OrderedDict
import numpy as np

from ..core.hierarchy import Hierarchy
from ..core.task import Level, Task
from ..mpc.affine import Affine, Layout
from .expressions import Node, evaluate, names

#: how many structures a program keeps (a walk has a few tens: one per footstep pattern)
KEPT = 64

_INF = np.inf


def per_row(value, rows: int, layout: Layout = Layout()) -> np.ndarray:
    """A number (every row), one value per component of a period (tiled over the periods) or
    one value per row."""
    v = np.asarray(value, dtype=float)
    if v.ndim == 0:
        return np.full(rows, float(v))
    if v.size == rows:
        return v
    w = layout.width
    if v.size == w and rows % w == 0:
        return np.tile(v, rows // w)
    per = f"{w} values (one per component {', '.join(layout.components)}), " if w > 1 and layout.components else ""
    raise ValueError(f"expected a number, {per}or {rows} values, got {v.size} values")


# -- offsets of the tasks' expressions as functions of the leaves' offsets -------------------
_LEAF, _TAKE, _SCALE, _NEG, _ADD = range(5)


class _Symbolic:
    """An expression while a structure is compiled: its :class:`Affine` and how its offset
    is made from the leaves' offsets (the operations :func:`~.expressions.evaluate` applies)."""

    __slots__ = ("affine", "op")

    def __init__(self, affine: Affine, op: tuple) -> None:
        self.affine, self.op = affine, op

    @property
    def size(self) -> int:
        return self.affine.size

    @property
    def layout(self) -> Layout:
        return self.affine.layout

    def component(self, name: str) -> _Symbolic:
        idx, layout = self.affine.layout.component(name, self.affine.size)
        return _Symbolic(self.affine.rows(idx, layout), (_TAKE, self.op, idx))

    def select(self, index) -> _Symbolic:
        idx = self.affine.selection(index)
        return _Symbolic(self.affine.rows(idx), (_TAKE, self.op, idx))

    def scale(self, k: float) -> _Symbolic:
        return _Symbolic(self.affine.scale(k), (_SCALE, k, self.op))

    def __neg__(self) -> _Symbolic:
        return _Symbolic(-self.affine, (_NEG, self.op))

    def __add__(self, other: _Symbolic) -> _Symbolic:
        return _Symbolic(self.affine + other.affine, (_ADD, self.op, other.op))


def offset(op: tuple, leaves: list[np.ndarray]) -> np.ndarray:
    """The offset ``m`` of a compiled expression from the offsets of the leaves."""
    kind = op[0]
    if kind == _LEAF:
        return leaves[op[1]]
    if kind == _TAKE:
        return offset(op[1], leaves)[op[2]]
    if kind == _SCALE:
        return op[1] * offset(op[2], leaves)
    if kind == _NEG:
        return -offset(op[1], leaves)
    return offset(op[1], leaves) + offset(op[2], leaves)


# -- one compiled structure --------------------------------------------------------------------
_WITHIN, _BOUNDS, _TARGET = "within", "bounds", "target"


class TaskRows:
    """A task on an expression of ``affine``'s shape: its bounds' sources and, in a
    structure, where its rows are and its offset map ``op``."""

    __slots__ = ("name", "kind", "op", "rows", "layout", "region", "reference", "lower", "upper", "level", "span", "A")

    def __init__(self, t, affine: Affine, op: tuple | None = None) -> None:
        self.name, self.kind, self.op = t.name, t.kind, op
        self.rows, self.layout = affine.size, affine.layout
        self.region = t.region
        self.reference = t.target if t.kind == _TARGET and isinstance(t.target, str) else None
        n = self.rows
        if t.kind == _BOUNDS:
            self.lower = per_row(-_INF if t.lower is None else t.lower, n, self.layout)
            self.upper = per_row(_INF if t.upper is None else t.upper, n, self.layout)
        elif t.kind == _TARGET and self.reference is None:
            self.lower = self.upper = per_row(t.target, n, self.layout)
        else:
            self.lower = self.upper = None

    def bounds(self, step) -> tuple[np.ndarray, np.ndarray]:
        """This step's ``(lo, hi)`` of the rows before the offset and the gain."""
        if self.kind == _WITHIN:
            lo, hi = step.regions[self.region]
            if lo.size != self.rows:
                raise ValueError(f"region '{self.region}' has {lo.size} rows, the expression {self.rows}")
            return lo, hi
        if self.reference is not None:
            lo = per_row(step.references[self.reference], self.rows, self.layout)
            return lo, lo
        return self.lower, self.upper


class _LevelRows:
    """A level of a structure: its stacked rows ``M`` and per-row weights (read-only), its
    tasks' spans, the per-row gains (``None`` when every gain is 1) and whether every task is
    a target (``lower = upper``)."""

    __slots__ = ("M", "weights", "gains", "spans", "tasks", "targets")

    def __init__(self, tasks: list[TaskRows], blocks: list[np.ndarray], weights: list[float], gains: list[float]) -> None:
        self.tasks = tasks
        self.targets = all(t.kind == _TARGET for t in tasks)  # lower = upper on every row
        self.M = _frozen(np.vstack(blocks))
        sizes = [t.rows for t in tasks]
        self.weights = _frozen(np.concatenate([np.full(m, w) for m, w in zip(sizes, weights)]))
        self.gains = None if all(g == 1.0 for g in gains) else _frozen(np.concatenate([np.full(m, g) for m, g in zip(sizes, gains)]))
        starts = np.concatenate([[0], np.cumsum(sizes)]).tolist()
        self.spans = tuple((t.name, w, slice(a, b)) for t, w, a, b in zip(tasks, weights, starts[:-1], starts[1:]))
        for t, (_, _, s) in zip(tasks, self.spans):
            t.span, t.A = s, self.M[s]


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


class Structure:
    """The compiled structure of a program's steps (see the module docstring)."""

    def __init__(self, program, step, leaf_names: tuple[str, ...], leaves: list[Affine]) -> None:
        self.leaves = [(a.M, a.layout) for a in leaves]  # held: their ids are the key
        syms: dict[str, _Symbolic] = {name: _Symbolic(a, (_LEAF, j)) for j, (name, a) in enumerate(zip(leaf_names, leaves))}

        def lookup(name: str) -> _Symbolic:
            made = syms.get(name)
            if made is None:
                made = syms[name] = evaluate(program.definitions[name], lookup)
            return made

        n = int(sum(step.variables.values()))
        self.variables = dict(step.variables)
        tasks: dict[str, tuple[TaskRows, np.ndarray]] = {}
        for name, t in program.tasks.items():
            sym = evaluate(t.expression, lookup)
            A = t.gain * sym.affine.M
            if not np.isfinite(A).all():
                raise ValueError(f"task {name!r}: A has non-finite entries")
            if A.shape[1] != n:
                raise ValueError(f"task {name!r} has {A.shape[1]} columns, the hierarchy has {n} variables")
            tasks[name] = (TaskRows(t, sym.affine, sym.op), A)
        self.order = [rows for rows, _ in tasks.values()]  # the spec's order, for the first error
        seen: set[str] = set()
        self.levels = []
        for k, lv in enumerate(program.levels):
            for name, _ in lv:
                if name in seen:
                    raise ValueError(f"task {name!r} is used twice")
                seen.add(name)
                tasks[name][0].level = k
            self.levels.append(_LevelRows([tasks[name][0] for name, _ in lv], [tasks[name][1] for name, _ in lv],
                                          [float(w) for _, w in lv], [program.tasks[name].gain for name, _ in lv]))
        self.layouts = {rows.name: rows.layout for rows in self.order}

    def hierarchy(self, step, leaves: list[Affine]) -> Hierarchy:
        """The hierarchy of ``step`` (whose leaves are ``leaves``): only its numbers are made.
        A level's rows are valid exactly when ``upper - lower >= 0`` on every row: NaN (a
        NaN bound, or ``inf - inf`` of a lower bound of ``+inf`` or an upper of ``-inf``)
        and negative values fail."""
        ms = [a.m for a in leaves]
        levels = []
        for lv in self.levels:
            tasks = lv.tasks
            if len(tasks) == 1:
                t = tasks[0]
                m = offset(t.op, ms)
                lo, hi = t.bounds(step)
            else:
                parts = [(offset(t.op, ms),) + t.bounds(step) for t in tasks]
                m, lo, hi = (np.concatenate(p) for p in zip(*parts))
                if lv.targets:
                    hi = lo
            lower = lo - m
            if lv.gains is not None:
                lower *= lv.gains
            if hi is lo:
                upper = lower.copy()
            else:
                upper = hi - m
                if lv.gains is not None:
                    upper *= lv.gains
            if not (upper - lower).min(initial=_INF) >= 0.0:
                self._raise(step, ms)
            lower.setflags(write=False)
            upper.setflags(write=False)
            levels.append(Level.stacked_rows(lv.M, lower, upper, lv.weights, lv.spans))
        return Hierarchy.trusted(self.variables, tuple(levels))

    def _raise(self, step, ms: list[np.ndarray]) -> None:
        """Report the first ill-defined task in the spec's order, as :class:`Task` does."""
        for t in self.order:
            m = offset(t.op, ms)
            lo, hi = t.bounds(step)
            g = self.levels[t.level].gains
            g = 1.0 if g is None else g[t.span]
            Task(t.name, t.A, g * (lo - m), g * (hi - m))
        raise AssertionError("a level's rows failed the check but none of its tasks")


class Structures:
    """The structures of one program, by the identity of their leaves (see the module docstring)."""

    def __init__(self) -> None:
        self.kept: OrderedDict[tuple, Structure] = OrderedDict()
        self.leaf_names: tuple[str, ...] | None = None

    def hierarchy(self, program, step) -> tuple[Hierarchy, dict[str, Layout]]:
        if self.leaf_names is None:
            self.leaf_names = leaf_names(program.definitions, [t.expression for t in program.tasks.values()])
        exprs = step.expressions
        leaves = [exprs[name] for name in self.leaf_names]
        key = tuple(id(x) for a in leaves for x in (a.M, a.layout))
        s = self.kept.get(key)
        if s is None or s.variables != step.variables:
            s = Structure(program, step, self.leaf_names, leaves)
            if not any(a.M.flags.writeable for a in leaves):
                self.kept[key] = s
                if len(self.kept) > KEPT:
                    self.kept.popitem(last=False)
        else:
            self.kept.move_to_end(key)
        return s.hierarchy(step, leaves), s.layouts


def leaf_names(definitions: dict[str, Node], expressions: list[Node]) -> tuple[str, ...]:
    """The model's expressions that ``expressions`` use, directly or through ``definitions``."""
    out: list[str] = []
    seen: set[str] = set()

    def visit(node: Node) -> None:
        for ref in names(node):
            if ref.name in seen:
                continue
            seen.add(ref.name)
            if ref.name in definitions:
                visit(definitions[ref.name])
            else:
                out.append(ref.name)

    for node in expressions:
        visit(node)
    return tuple(out)

