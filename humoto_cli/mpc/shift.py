"""Hot starts of a receding horizon: the previous control step's plan and active set moved
by one control period, as the model declares through the :class:`Layout` of every variable
block and every task's expression (:func:`~humoto_cli.mpc.affine.shift_rows`)."""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..core.hierarchy import Activation, ActiveSet, Hierarchy
from .affine import Layout, shift_rows


def shift_solution(old: np.ndarray, old_variables: dict[str, int], variables: dict[str, int],
                   layouts: dict[str, Layout]) -> np.ndarray:
    """The previous solution ``old`` (laid out by ``old_variables``) moved by one control
    period into the blocks ``variables``: each block by its layout (a block that is new
    starts from zero)."""
    return np.append(old, 0.0)[solution_map(old_variables, variables, layouts)]


def solution_map(old_variables: dict[str, int], variables: dict[str, int], layouts: dict[str, Layout]) -> np.ndarray:
    """The index map of :func:`shift_solution`: where each entry of the shifted solution
    comes from in the previous one, or its length for a zero."""
    return _solution_map(tuple(old_variables.items()), tuple((name, size, layouts.get(name)) for name, size in variables.items()))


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


def code_map(old_spans: tuple, new_spans: tuple, layouts: dict[str, Layout]) -> np.ndarray:
    """Where each of the stacked rows of a hierarchy (levels of spans ``new_spans``, see
    :attr:`~humoto_cli.core.task.Level.spans`) takes its activation code from, in the stacked
    codes of the previous one (``old_spans``; :attr:`Solution.stacked_codes`): each task's rows
    moved by the layout of its expression, as :func:`shift_active_set` moves them; rows that
    enter and tasks that are new point past the end (an inactive code is appended there)."""
    old, at = {}, 0
    for level in old_spans:
        for name, _, rows in level:
            old[name] = (at + rows.start, rows.stop - rows.start)
        at += level[-1][2].stop if level else 0
    parts = []
    for level in new_spans:
        for name, _, rows in level:
            size = rows.stop - rows.start
            prev = old.get(name)
            if prev is None:
                parts.append(np.full(size, at, dtype=int))
                continue
            start, m = prev
            moved = np.array(_row_map(m, layouts[name], size), dtype=int)
            parts.append(np.where(moved < m, start + moved, at))
    out = np.concatenate(parts) if parts else np.zeros(0, dtype=int)
    out.setflags(write=False)
    return out


#: index maps kept by a :class:`HotStart` (a receding horizon cycles through few structures)
MAPS_KEPT = 64
# the entry appended to the kept solution and codes (a new variable's guess, a new row's
# code: inactive), one array each (``np.append`` costs more in calls than the copy)
_ZERO = np.zeros(1)
_INACTIVE = np.zeros(1, dtype=np.int8)
_ZERO.setflags(write=False)
_INACTIVE.setflags(write=False)


@dataclass
class HotStart:
    """What each step starts from (``mode``: ``solution_and_active_set``, ``solution``,
    ``active_set`` or ``none``): the previous optimal step's answer, shifted.  The active set
    is the stacked activation codes of the previous hierarchy
    (:attr:`~humoto_cli.core.hierarchy.Solution.stacked_codes`), made from the kept solution
    when a solve asks for the guess, and moved by one index map
    per pair of structures (:func:`code_map`, kept while the levels' spans and the tasks'
    layouts are those objects: a compiled structure shares them between its steps)."""

    mode: str
    _chi: np.ndarray | None = None  # the last solution, then a zero
    _variables: tuple = ()  # the last solution's blocks (name, size)
    _solution = None  # the last solution (its codes are made when a guess asks for them)
    _hierarchy: Hierarchy | None = None  # the last solution's (its levels' spans are read when a guess asks for them)
    _maps: OrderedDict = field(default_factory=OrderedDict)  # code maps (see _map)
    _solution_maps: OrderedDict = field(default_factory=OrderedDict)  # see _solution_index

    @property
    def _active_set(self) -> bool:
        return self.mode in ("solution_and_active_set", "active_set")

    def guesses(self, step, hierarchy: Hierarchy, task_layouts: dict[str, Layout]):
        """The solution guess and the active-set guess of ``step`` (``None`` where the mode
        has none); the active-set guess as a function giving the stacked codes of the
        hierarchy's rows, shifted when the solver asks for them (see
        :meth:`~humoto_cli.solvers.Solver.solve`)."""
        if self._chi is None:
            return None, None
        guess = active = None
        if self.mode in ("solution_and_active_set", "solution"):
            guess = self._chi[self._solution_index(step.variables, step.layouts)]
        if self._active_set:
            solution = self._solution

            def active():
                codes = solution.working_codes
                codes = np.concatenate((solution.stacked_codes if codes is None else codes, _INACTIVE))
                return codes[self._map(tuple([level.spans for level in hierarchy.levels]), task_layouts)]
        return guess, active

    def _solution_index(self, variables: dict[str, int], layouts: dict[str, Layout]) -> np.ndarray:
        """The :func:`solution_map` from the last solution's blocks to ``variables`` (kept by
        the blocks' names and sizes, for the layouts it was made with)."""
        key = (self._variables, tuple(variables.items()))
        entry = self._solution_maps.get(key)
        if entry is not None and entry[0] == layouts:
            self._solution_maps.move_to_end(key)
            return entry[1]
        idx = solution_map(dict(self._variables), variables, layouts)
        self._solution_maps[key] = (dict(layouts), idx)
        if len(self._solution_maps) > MAPS_KEPT:
            self._solution_maps.popitem(last=False)
        return idx

    def _map(self, spans: tuple, layouts: dict[str, Layout]) -> np.ndarray:
        """The :func:`code_map` from the last hierarchy's rows to those of levels ``spans``
        (an entry holds the spans it was made for: their ids cannot be reused while it is kept)."""
        old = tuple([level.spans for level in self._hierarchy.levels])
        key = (*map(id, old), None, *map(id, spans), id(layouts))
        entry = self._maps.get(key)
        if entry is not None and entry[1] == layouts:
            self._maps.move_to_end(key)
            return entry[3]
        idx = code_map(old, spans, layouts)
        self._maps[key] = (old, dict(layouts), spans, idx)
        if len(self._maps) > MAPS_KEPT:
            self._maps.popitem(last=False)
        return idx

    def remember(self, step, hierarchy: Hierarchy, solution) -> None:
        """Keep what the next step needs (the solution, its layout and, when the mode uses
        it, the solution of ``hierarchy`` whose active set, the backend's working set or the
        rows within tolerance of a side (:attr:`Solution.working_codes`,
        :attr:`Solution.stacked_codes`), is made when the next step's solve asks for it)."""
        self._chi, self._variables = np.concatenate((solution.chi, _ZERO)), tuple(step.variables.items())
        if self._active_set:
            self._solution, self._hierarchy = solution, hierarchy
