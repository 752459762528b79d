"""Hot starts of a receding horizon: the previous control step's plan and active set moved
by one control period, as the model declares through the :class:`Layout` of every variable
block and every task's expression (:func:`~humoto_cli.mpc.affine.shift_rows`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..core.hierarchy import Activation, ActiveSet, Hierarchy
from .affine import Layout, shift_rows


def shift_solution(old: np.ndarray, old_variables: dict[str, int], variables: dict[str, int],
                   layouts: dict[str, Layout]) -> np.ndarray:
    """The previous solution ``old`` (laid out by ``old_variables``) moved by one control
    period into the blocks ``variables``: each block by its layout (a block that is new
    starts from zero)."""
    idx = _solution_map(tuple(old_variables.items()), tuple((name, size, layouts.get(name)) for name, size in variables.items()))
    return np.append(old, 0.0)[idx]


@lru_cache(maxsize=1024)
def _solution_map(old: tuple[tuple[str, int], ...], new: tuple[tuple[str, int, Layout], ...]) -> np.ndarray:
    """Where each entry of the shifted solution comes from: an index of the previous solution,
    or its length for a zero (:func:`shift_rows` applied to the indices)."""
    end = sum(size for _, size in old)
    blocks, start = {}, 0
    for name, size in old:
        blocks[name] = np.arange(start, start + size)
        start += size
    parts = [np.full(size, end) if name not in blocks else shift_rows(blocks[name], layout, size, fill=end)
             for name, size, layout in new]
    out = np.concatenate(parts) if parts else np.zeros(0, dtype=int)
    out.setflags(write=False)
    return out


def shift_active_set(old: ActiveSet, layouts: dict[str, Layout], sizes: dict[str, int]) -> ActiveSet:
    """The previous active set moved like the solution: each task's rows by the layout of
    its expression (rows that enter are inactive).  Equality rows are always active: their
    guess is not used."""
    out: ActiveSet = {}
    for name, rows in sizes.items():
        prev = old.get(name)
        if prev is None:
            continue
        ext = [*prev, Activation.INACTIVE]
        out[name] = [ext[i] for i in _row_map(len(prev), layouts[name], rows)]
    return out


@lru_cache(maxsize=1024)
def _row_map(old: int, layout: Layout, size: int) -> list[int]:
    """Where each of ``size`` shifted rows comes from: one of ``old`` rows, or ``old`` for a
    row that enters (:func:`shift_rows` applied to the indices)."""
    return shift_rows(np.arange(old), layout, size, fill=old).tolist()


@dataclass
class HotStart:
    """What each step starts from (``mode``: ``solution_and_active_set``, ``solution``,
    ``active_set`` or ``none``): the previous optimal step's answer, shifted."""

    mode: str
    _chi: np.ndarray | None = None
    _variables: dict[str, int] | None = None
    _active: ActiveSet | None = None
    _spans: tuple = ()  # the spans of the last hierarchy's levels, and the rows of each task
    _sizes: dict | None = None

    def guesses(self, step, hierarchy: Hierarchy, task_layouts: dict[str, Layout]) -> tuple[np.ndarray | None, ActiveSet | None]:
        """The solution and active-set guesses of ``step`` (``None`` where the mode has none)."""
        if self._chi is None:
            return None, None
        guess = active = None
        if self.mode in ("solution_and_active_set", "solution"):
            guess = shift_solution(self._chi, self._variables, step.variables, step.layouts)
        if self.mode in ("solution_and_active_set", "active_set"):
            spans = tuple(level.spans for level in hierarchy.levels)
            if spans != self._spans:  # (one structure's levels share their spans: compared by identity first)
                self._spans, self._sizes = spans, {name: s.stop - s.start for lv in spans for name, _, s in lv}
            active = shift_active_set(self._active, task_layouts, self._sizes)
        return guess, active

    def remember(self, step, solution) -> None:
        """Keep what the next step needs (the solution, its layout and active set)."""
        self._chi, self._variables, self._active = solution.chi.copy(), dict(step.variables), solution.active_set
