"""Affine expressions of the decision vector, ``value = M chi + m``, and how their rows move
from one control step to the next.

Every quantity a controller spec names (the CoM velocity over the horizon, the CoP in the
world, footsteps, a linear system's outputs, ...) is one of these, formed anew at every
control step.  A :class:`Layout` says how the rows are laid out over the horizon, which is
what a hot start needs to shift the previous plan by one control period, and what the
expression grammar needs to pick named components (``.x``, ``.vx``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

#: the horizon recedes by one sampling interval: the first period's rows are dropped and the
#: last period's rows start from zero (inactive constraints)
INTERVAL = "interval"
#: one period per variable footstep (walking): the first period is dropped only when there are
#: fewer periods than before (a footstep was made); new periods enter at the end
STEP = "step"
#: rows that do not move
FIXED = "fixed"
#: as :data:`INTERVAL`, but the period that enters at the end repeats the last one (a
#: state-like variable, the walking MPC's DCM: :mod:`humoto_cli.families.walking.dcm`)
INTERVAL_HOLD = "interval_hold"


@dataclass(frozen=True)
class Layout:
    """Rows made of ``width`` rows per period (a sampling interval or a footstep), the rows of
    one period named by ``components`` (e.g. ``("x", "y")``; empty: unnamed).

    ``kind`` says how a plan of these rows shifts by one control period: :data:`INTERVAL`,
    :data:`STEP` or :data:`FIXED` (see :func:`shift_rows`)."""

    kind: str = FIXED
    width: int = 1
    components: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in (INTERVAL, STEP, FIXED, INTERVAL_HOLD):
            raise ValueError(f"unknown layout kind {self.kind!r}")
        if self.components and len(self.components) != self.width:
            raise ValueError(f"{len(self.components)} component names for {self.width} rows per period")

    def component(self, name: str, rows: int) -> tuple[np.ndarray, Layout]:
        """The row indices of component ``name`` in an expression of ``rows`` rows, and the
        layout of that selection (one row per period)."""
        if name not in self.components:
            known = ", ".join(f".{c}" for c in self.components) or "none"
            raise ValueError(f"no component .{name} (components: {known})")
        if rows % self.width:
            raise ValueError(f"{rows} rows are not whole periods of {self.width}")
        return np.arange(self.components.index(name), rows, self.width), Layout(self.kind, 1, ())


#: rows that do not move, unnamed (the layout of an expression that says none)
FIXED_ROWS = Layout()
#: [x, y] pairs per sampling interval, the layout of most walking and Pepper expressions
XY_INTERVALS = Layout(INTERVAL, 2, ("x", "y"))
#: [x, y] pairs per variable footstep
XY_STEPS = Layout(STEP, 2, ("x", "y"))
#: a fixed [x, y] pair
XY = Layout(FIXED, 2, ("x", "y"))


def shift_rows(old: np.ndarray, layout: Layout, size: int, fill=0.0) -> np.ndarray:
    """The rows ``old`` of a plan moved by one control period into ``size`` rows.

    * :data:`INTERVAL`: the first period (``width`` rows) is dropped, the rest moves up and
      the tail is ``fill`` (``old[w:]`` then ``fill``), cut or padded to ``size``;
    * :data:`STEP`: when there are fewer rows than before the first period was consumed and is
      dropped; the rest is kept in place, cut to ``size`` or padded with ``fill`` at the end;
    * :data:`FIXED`: kept in place (padded with ``fill``) unless there are fewer rows now,
      when nothing is known of them (all ``fill``);
    * :data:`INTERVAL_HOLD`: as :data:`INTERVAL`, the tail a copy of the last period.
    """
    old = np.asarray(old)
    out = np.empty(size, dtype=old.dtype)
    out.fill(fill)  # (np.full would turn a str-enum fill of an object array into a string)
    if layout.kind in (INTERVAL, INTERVAL_HOLD):
        kept = old[layout.width:]
    elif layout.kind == STEP:
        kept = old[layout.width:] if size < old.size else old
    else:
        kept = old if old.size <= size else old[:0]
    k = min(size, kept.size)
    out[:k] = kept[:k]
    if layout.kind == INTERVAL_HOLD and k < size and old.size >= layout.width:
        out[k:] = np.resize(old[-layout.width:], size - k)
    return out


@dataclass(frozen=True)
class Affine:
    M: np.ndarray  # (rows, n)
    m: np.ndarray  # (rows,)
    layout: Layout = Layout()

    def __init__(self, M: np.ndarray, m: np.ndarray, layout: Layout = FIXED_ROWS) -> None:
        # (frozen: the fields are written once, here, without the generated __init__'s
        # object.__setattr__ per field: a step makes a few tens of expressions)
        self.__dict__.update(M=M, m=m, layout=layout)

    @property
    def size(self) -> int:
        return self.M.shape[0]

    def value(self, chi: np.ndarray) -> np.ndarray:
        return self.M @ chi + self.m

    def with_layout(self, layout: Layout) -> Affine:
        return replace(self, layout=layout)

    def __add__(self, other: Affine) -> Affine:
        if self.size != other.size:
            raise ValueError(f"cannot add expressions of {self.size} and {other.size} rows")
        return Affine(self.M + other.M, self.m + other.m, self.layout if self.layout == other.layout else Layout())

    def __neg__(self) -> Affine:
        return Affine(-self.M, -self.m, self.layout)

    def __sub__(self, other: Affine) -> Affine:
        return self + (-other)

    def scale(self, k: float) -> Affine:
        return Affine(k * self.M, k * self.m, self.layout)

    def rows(self, index, layout: Layout = Layout()) -> Affine:
        """Rows ``index`` (an index array or a slice) with the given layout."""
        return Affine(self.M[index], self.m[index], layout)

    def select(self, index) -> Affine:
        """Rows ``index`` (an int or a slice, as in Python; out of range is an error).  A
        selection has no layout any more (its hot-start guess is kept, not shifted)."""
        return self.rows(self.selection(index))

    def selection(self, index) -> np.ndarray:
        """The row indices of :meth:`select` ``(index)``."""
        if isinstance(index, int) and not -self.size <= index < self.size:
            raise ValueError(f"index {index} out of range: the expression has {self.size} rows")
        idx = np.atleast_1d(np.arange(self.size)[index])
        if idx.size == 0:
            raise ValueError(f"the selection [{_slice_text(index)}] of {self.size} rows is empty")
        return idx

    def component(self, name: str) -> Affine:
        """The rows of component ``name`` of every period (``.x`` of [x, y] pairs)."""
        idx, layout = self.layout.component(name, self.size)
        return self.rows(idx, layout)


def _slice_text(index) -> str:
    if isinstance(index, slice):
        return ":".join("" if v is None else str(v) for v in (index.start, index.stop, index.step))
    return str(index)


class Expressions(Mapping):
    """The named expressions of a step, each formed when first asked for (a step's tasks use
    a few of them; logging the plan asks for the world CoP and footsteps).  A factory gets
    this mapping, and in it the step's ``context`` (what the factories of a model share
    between its steps leave to the step: its state, its matrices)."""

    def __init__(self, factories: dict[str, Callable[[Expressions], Affine]], context=None) -> None:
        self._factories = factories
        self.context = context
        self._made: dict[str, Affine] = {}

    def __getitem__(self, name: str) -> Affine:
        made = self._made.get(name)  # (a miss is the common case: no KeyError raised for it)
        if made is None:
            made = self._made[name] = self._factories[name](self)
        return made

    def __contains__(self, name) -> bool:
        return name in self._factories

    def __iter__(self):
        return iter(self._factories)

    def __len__(self) -> int:
        return len(self._factories)
