"""Hot starts of a receding horizon: the previous control step's plan and active set moved
by one control period, as the model declares through the :class:`Layout` of every variable
block and every task's expression (:func:`~humoto_cli.mpc.affine.shift_rows`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.hierarchy import Activation, ActiveSet, Hierarchy
from .affine import Layout, shift_rows


def shift_solution(old: np.ndarray, old_variables: dict[str, int], variables: dict[str, int],
                   layouts: dict[str, Layout]) -> np.ndarray:
    """The previous solution ``old`` (laid out by ``old_variables``) moved by one control
    period into the blocks ``variables``: each block by its layout (a block that is new
    starts from zero)."""
    out, start, blocks = [], 0, {}
    for name, size in old_variables.items():
        blocks[name] = old[start:start + size]
        start += size
    for name, size in variables.items():
        prev = blocks.get(name)
        out.append(np.zeros(size) if prev is None else shift_rows(prev, layouts[name], size))
    return np.concatenate(out) if out else np.zeros(0)


def shift_active_set(old: ActiveSet, layouts: dict[str, Layout], sizes: dict[str, int]) -> ActiveSet:
    """The previous active set moved like the solution: each task's rows by the layout of
    its expression (rows that enter are inactive).  Equality rows are always active: their
    guess is not used."""
    out: ActiveSet = {}
    for name, rows in sizes.items():
        prev = old.get(name)
        if prev is None:
            continue
        out[name] = list(shift_rows(np.array(prev, dtype=object), layouts[name], rows, fill=Activation.INACTIVE))
    return out


@dataclass
class HotStart:
    """What each step starts from (``mode``: ``solution_and_active_set``, ``solution``,
    ``active_set`` or ``none``): the previous optimal step's answer, shifted."""

    mode: str
    _chi: np.ndarray | None = None
    _variables: dict[str, int] | None = None
    _active: ActiveSet | None = None

    def guesses(self, step, hierarchy: Hierarchy, task_layouts: dict[str, Layout]) -> tuple[np.ndarray | None, ActiveSet | None]:
        """The solution and active-set guesses of ``step`` (``None`` where the mode has none)."""
        if self._chi is None:
            return None, None
        guess = active = None
        if self.mode in ("solution_and_active_set", "solution"):
            guess = shift_solution(self._chi, self._variables, step.variables, step.layouts)
        if self.mode in ("solution_and_active_set", "active_set"):
            active = shift_active_set(self._active, task_layouts, {t.task.name: t.task.n_rows for t in hierarchy.tasks()})
        return guess, active

    def remember(self, step, solution) -> None:
        """Keep what the next step needs (the solution, its layout and active set)."""
        self._chi, self._variables, self._active = solution.chi.copy(), dict(step.variables), solution.active_set
