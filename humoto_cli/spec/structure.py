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
later step of that structure writes only its numbers, into fresh read-only vectors over the
stacked rows of all levels: ``lower = gain * (lo - m)``, ``upper = gain * (hi - m)``, and one
cheap check (no NaN, ``lower <= upper``, no lower bound of ``+inf`` nor upper of ``-inf``);
an ill-defined row is then reported by :class:`~humoto_cli.core.task.Task`'s own validation,
naming the task, as without a structure.  The levels share the structure's read-only ``M``
and per-row weights (the same objects at every step of the structure: a solver may keep what
it made of them) and their tasks' spans; their tasks are views, made when asked for.

The key of a structure is the identity of the leaves' matrices and layouts; the structure
holds them, so that no other array can take their ``id`` while it is kept (at most
:data:`KEPT` structures, the least recently used dropped).  A leaf whose matrix is writeable
could change in place: such a step is not kept by identity, nor is a step whose ``fresh``
(if it has one) names a leaf: the model makes that leaf's matrix anew at every step (Pepper's
body offset, which turns with the heading), so that a structure of it is never seen again.

What a structure compiles besides its rows ``gain * M`` (the tasks' maps, their spans and
weights, the checks of columns and names) depends only on the shapes and layouts of the
leaves and on the variables: a step whose leaves are new matrices of shapes seen before (a
model whose matrices change at every step, a walk that turns) takes the structure of those
shapes *restacked* (the last step's when its leaves have the same shapes and layouts): the
rows of the tasks that use a leaf whose matrix is not that structure's are made from the new
matrices by the tasks' maps (the operations of :class:`Affine` on the matrices, so the same
numbers as a compile), checked finite and stacked with the other rows of their level; the
other levels keep their rows (the same read-only objects: a solver keeps what it made of
them), and the rest is shared.  A step pays for the rows that changed.
"""

from __future__ import annotations

from collections import OrderedDict
import numpy as np

from ..core.hierarchy import Hierarchy
from ..core.task import Level, Task
from ..mpc.affine import Affine, Layout
from .expressions import Node, evaluate, names

#: how many structures a program keeps by identity and by shape (a straight walk has a few tens,
#: one per footstep pattern; a turning walk about a hundred: as many as the horizons' matrices
#: kept, :func:`~humoto_cli.families.walking.walking_mpc._shape`)
KEPT = 256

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


class _Lookup:
    """The leaves and the spec's own expressions while a structure is compiled, each
    evaluated once (an object, not a recursive closure: that would be a reference cycle)."""

    def __init__(self, definitions: dict[str, Node], made: dict[str, _Symbolic]) -> None:
        self.definitions, self.made = definitions, made

    def __call__(self, name: str) -> _Symbolic:
        made = self.made.get(name)
        if made is None:
            made = self.made[name] = evaluate(self.definitions[name], self)
        return made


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


def _used(op: tuple) -> frozenset[int]:
    """The leaves (their indices) a compiled expression is made of."""
    kind = op[0]
    if kind == _LEAF:
        return frozenset((op[1],))
    if kind == _ADD:
        return _used(op[1]) | _used(op[2])
    return _used(op[2] if kind == _SCALE else op[1])


# -- one compiled structure --------------------------------------------------------------------
_WITHIN, _BOUNDS, _TARGET = "within", "bounds", "target"


class TaskRows:
    """A task on an expression of ``affine``'s shape: its bounds' sources and, in a
    structure, where its rows are and its offset map ``op``."""

    __slots__ = ("name", "kind", "op", "rows", "layout", "region", "reference", "lower", "upper")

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
    """A level of a structure: its stacked rows ``M`` and per-row weights (read-only) and
    its tasks' spans."""

    __slots__ = ("M", "weights", "spans", "tasks", "equalities")

    def __init__(self, tasks: list[TaskRows], blocks: list[np.ndarray], weights: list[float]) -> None:
        self.tasks = tasks
        #: every task a target (``equals``): its rows' lower and upper bounds are made from
        #: the same numbers by the same operations (:meth:`Structure.rows`), equal to the bit
        self.equalities = all(t.kind == _TARGET for t in tasks)
        self.M = _frozen(np.vstack(blocks))
        sizes = [t.rows for t in tasks]
        self.weights = _frozen(np.concatenate([np.full(m, w) for m, w in zip(sizes, weights)]))
        starts = np.concatenate([[0], np.cumsum(sizes)]).tolist()
        self.spans = tuple((t.name, w, slice(a, b)) for t, w, a, b in zip(tasks, weights, starts[:-1], starts[1:]))

    def restacked(self, M: np.ndarray) -> _LevelRows:
        """This level with the stacked rows ``M`` (read-only) of another step of its shape."""
        out = object.__new__(_LevelRows)
        out.tasks, out.M, out.weights, out.spans, out.equalities = self.tasks, M, self.weights, self.spans, self.equalities
        return out


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


class Structure:
    """The compiled structure of a program's steps (see the module docstring)."""

    def __init__(self, program, step, leaf_names: tuple[str, ...], leaves: list[Affine]) -> None:
        self.leaves = [(a.M, a.layout) for a in leaves]  # held: their ids are the key
        lookup = _Lookup(program.definitions, {name: _Symbolic(a, (_LEAF, j)) for j, (name, a) in enumerate(zip(leaf_names, leaves))})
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
        for lv in program.levels:
            for name, _ in lv:
                if name in seen:
                    raise ValueError(f"task {name!r} is used twice")
                seen.add(name)
            self.levels.append(_LevelRows([tasks[name][0] for name, _ in lv], [tasks[name][1] for name, _ in lv],
                                          [float(w) for _, w in lv]))
        self.layouts = {rows.name: rows.layout for rows in self.order}
        # every task, level by level, with its leaf when its expression is one
        self.stacked = [(t, t.op[1] if t.op[0] == _LEAF else None) for lv in self.levels for t in lv.tasks]
        self.gain = {name: t.gain for name, t in program.tasks.items()}
        #: per level, the leaves each task's rows are made of
        self.uses = [[_used(t.op) for t in lv.tasks] for lv in self.levels]
        gains = [self.gain[t.name] for t, _ in self.stacked]
        self.gains = None if all(g == 1.0 for g in gains) else _frozen(np.tile(np.concatenate(  # (of [lower; upper])
            [np.full(t.rows, g) for (t, _), g in zip(self.stacked, gains)]), 2))
        ends = np.cumsum([lv.M.shape[0] for lv in self.levels]).tolist()
        self.slices = [slice(e - lv.M.shape[0], e) for e, lv in zip(ends, self.levels)]  # each level's in the stacked rows
        self.ranges = list(zip(self.slices, self.levels))
        #: :meth:`_plan` per set of leaves with new matrices (shared by the restacked copies; at
        #: most :data:`KEPT`, in practice the one or two sets a model changes)
        self.plans: dict[frozenset[int], list] = {}

    def changes(self, step, leaves: list[Affine]) -> frozenset[int] | None:
        """The leaves (indices) whose matrices are not this structure's (by identity) when
        ``step`` has this structure's variables and every leaf this structure's layout (the
        same object) and shape, else ``None``: then :meth:`restacked` makes the step's
        structure."""
        if list(self.variables.items()) != list(step.variables.items()):
            return None
        changed = []
        for j, (a, (M, layout)) in enumerate(zip(leaves, self.leaves)):
            if a.layout is not layout:
                return None
            if a.M is not M:
                if a.M.shape != M.shape:
                    return None
                changed.append(j)
        return frozenset(changed)

    def restacked(self, leaves: list[Affine], changed: frozenset[int] | None = None) -> Structure:
        """This structure on leaves of the same shapes and layouts of which some matrices
        differ (``changed``, their indices, when the caller knows them): the rows
        ``gain * M`` of the tasks that use a leaf whose matrix is not this structure's (by
        identity) are made by their maps from the leaves (the operations of :class:`Affine`
        on the matrices, as its offset from the offsets), checked finite and stacked with the
        other tasks' rows of their level; a level none of whose tasks uses such a leaf keeps
        its rows (the same read-only object), and the rest is shared."""
        Ms = [a.M for a in leaves]
        if changed is None:
            changed = frozenset([j for j, (M, (old, _)) in enumerate(zip(Ms, self.leaves)) if M is not old])
        plan = self.plans.get(changed)
        if plan is None:
            if len(self.plans) >= KEPT:
                self.plans.clear()
            plan = self.plans[changed] = self._plan(changed)
        out = object.__new__(Structure)
        out.__dict__.update(self.__dict__)
        out.leaves = [(a.M, a.layout) for a in leaves]
        if not plan:  # (no task on a new matrix: the same levels)
            return out
        levels = list(self.levels)
        for k, parts in plan:
            lv = levels[k]
            blocks = []
            for part in parts:
                if type(part) is slice:  # rows of tasks on unchanged leaves
                    blocks.append(lv.M[part])
                    continue
                name, op, g = part
                A = offset(op, Ms)
                if not np.isfinite(A).all():
                    raise ValueError(f"task {name!r}: A has non-finite entries")
                blocks.append(A if g == 1.0 else g * A)
            levels[k] = lv.restacked(_frozen(np.concatenate(blocks)))
        out.levels = levels
        out.ranges = list(zip(self.slices, levels))
        return out

    def _plan(self, changed: frozenset[int]) -> list[tuple[int, list]]:
        """What :meth:`restacked` makes when the leaves ``changed`` have new matrices: per
        level whose tasks use one of them, its rows in order, each run of tasks on unchanged
        leaves a slice of the level's rows, each task on a changed leaf ``(name, op, gain)``."""
        plan = []
        for k, (lv, uses) in enumerate(zip(self.levels, self.uses)):
            if all(changed.isdisjoint(used) for used in uses):
                continue
            parts: list = []
            for t, (_, _, span), used in zip(lv.tasks, lv.spans, uses):
                if not changed.isdisjoint(used):
                    parts.append((t.name, t.op, self.gain[t.name]))
                elif parts and type(parts[-1]) is slice:
                    parts[-1] = slice(parts[-1].start, span.stop)
                else:
                    parts.append(span)
            plan.append((k, parts))
        return plan

    def rows(self, step, leaves: list[Affine]) -> Hierarchy:
        """The hierarchy of ``step`` (whose leaves are ``leaves``): only its numbers are made,
        for all levels at once.  The rows are valid exactly when ``upper - lower >= 0`` on
        every row: NaN (a NaN bound, or ``inf - inf`` of a lower bound of ``+inf`` or an upper
        bound of ``-inf``) and negative values fail."""
        ms = [a.m for a in leaves]
        regions, references = step.regions, step.references
        m_parts, lo_parts, hi_parts = [], [], []
        for t, leaf in self.stacked:  # (TaskRows.bounds, inline: a step's tasks are few, its calls count)
            m_parts.append(ms[leaf] if leaf is not None else offset(t.op, ms))
            if t.lower is not None:  # numbers of the spec
                lo_parts.append(t.lower)
                hi_parts.append(t.upper)
            elif t.reference is None:
                lo, hi = regions[t.region]
                if lo.size != t.rows:
                    raise ValueError(f"region '{t.region}' has {lo.size} rows, the expression {t.rows}")
                lo_parts.append(lo)
                hi_parts.append(hi)
            else:
                lo = references[t.reference]
                if type(lo) is not np.ndarray or lo.shape != (t.rows,) or lo.dtype != np.float64:
                    lo = per_row(lo, t.rows, t.layout)
                lo_parts.append(lo)
                hi_parts.append(lo)
        # lower and upper in one vector: [lo; hi] - [m; m], times the gains (in place)
        bounds = np.concatenate(lo_parts + hi_parts)
        bounds -= np.concatenate(m_parts + m_parts)
        if self.gains is not None:
            bounds *= self.gains
        bounds.setflags(write=False)
        rows = bounds.size // 2
        lower, upper = bounds[:rows], bounds[rows:]
        if rows and not np.minimum.reduce(upper - lower) >= 0.0:
            self._raise(step, ms)
        return Hierarchy.trusted(self.variables, tuple(Level.stacked_rows(lv.M, lower[r], upper[r], lv.weights, lv.spans, lv.equalities)
                                                       for r, lv in self.ranges))

    def _raise(self, step, ms: list[np.ndarray]) -> None:
        """Report the first ill-defined task in the spec's order, as :class:`Task` does."""
        A = {name: lv.M[span] for lv in self.levels for name, _, span in lv.spans}
        for t in self.order:
            m = offset(t.op, ms)
            lo, hi = t.bounds(step)
            g = self.gain[t.name]
            Task(t.name, A[t.name], g * (lo - m), g * (hi - m))
        raise AssertionError("the rows failed the check but none of the tasks")


class Structures:
    """The structures of one program, by the identity of their leaves, and by their shapes
    (see the module docstring)."""

    def __init__(self) -> None:
        self.kept: OrderedDict[tuple, Structure] = OrderedDict()
        self.shapes: OrderedDict[tuple, Structure] = OrderedDict()  # by the leaves' shapes, layouts and the variables
        self.leaf_names: tuple[str, ...] | None = None
        self.last: Structure | None = None  # the last step's

    def __reduce__(self):
        """Pickled (a compiled scenario sent to a worker) or copied empty: the keys are object
        ids of this process."""
        return (Structures, ())

    def hierarchy(self, program, step) -> tuple[Hierarchy, dict[str, Layout]]:
        leaves = self.leaves(program, step)
        fresh = getattr(step, "fresh", None)
        if fresh and not fresh.isdisjoint(self.leaf_names):  # never seen again: not kept
            s = self.last = self._made(program, step, leaves)
            return s.rows(step, leaves), s.layouts
        key = tuple([id(x) for a in leaves for x in (a.M, a.layout)])
        s = self.kept.get(key)
        if s is None or s.variables != step.variables:
            s = self._made(program, step, leaves)
            if not any(a.M.flags.writeable for a in leaves):
                self.kept[key] = s
                if len(self.kept) > KEPT:
                    self.kept.popitem(last=False)
        else:
            self.kept.move_to_end(key)
        self.last = s
        return s.rows(step, leaves), s.layouts

    def _made(self, program, step, leaves: list[Affine]) -> Structure:
        """The structure of leaves not seen: the last step's restacked when the leaves have its
        shapes and layouts (the same objects), else a structure of their shapes restacked, or
        compiled."""
        last = self.last
        changed = None if last is None else last.changes(step, leaves)
        if changed is not None:
            return last.restacked(leaves, changed)
        shape = (tuple([(a.M.shape, a.layout) for a in leaves]), tuple(step.variables.items()))
        template = self.shapes.get(shape)
        if template is not None:
            self.shapes.move_to_end(shape)
            return template.restacked(leaves)
        s = self.shapes[shape] = Structure(program, step, self.leaf_names, leaves)
        if len(self.shapes) > KEPT:
            self.shapes.popitem(last=False)
        return s

    def leaves(self, program, step) -> list[Affine]:
        """The model's expressions of ``step`` that the tasks use (made by the model now)."""
        if self.leaf_names is None:
            self.leaf_names = leaf_names(program.definitions, [t.expression for t in program.tasks.values()])
        exprs = step.expressions
        return [exprs[name] for name in self.leaf_names]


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

