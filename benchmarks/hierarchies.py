"""General hierarchies for the solver benchmarks, and DAQP's own hierarchical mode on them.

:func:`whole_body` draws a hierarchy shaped like one exported from a whole-body + walking
controller (issue 13's 88-variable, 5-level case): level 1 simple bounds on most variables
(the unused ones at +-1e12, as exported), then levels of dense general rows, half equalities
and half two-sided inequalities (conflicting between levels), and a last level of as many
rows as variables and a few more (tracking and regularisation: the answer is unique).
:class:`DaqpHierarchy` is DAQP's ``break_points`` mode on the same levels, level 1 as its hard
bounds (it is feasible) and the soft weights set so that levels are raw least squares.
"""

from __future__ import annotations

from ctypes import c_int

import daqp
import numpy as np

from humoto_cli import Hierarchy, Level, Task, WeightedTask

#: (variables, rows per level after the bounds): 2 to 5 levels, 40 to 120 variables
SHAPES = ((40, (46,)), (60, (20, 66)), (88, (33, 3, 2, 97)), (120, (40, 6, 130)))
UNUSED = 1e12


def whole_body(n: int, sizes: tuple[int, ...], seed: int = 0) -> Hierarchy:
    """A random hierarchy of ``n`` variables: bounds, then levels of ``sizes`` rows."""
    rng = np.random.default_rng(seed)
    bounded = rng.random(n) < 0.85
    lb = np.where(bounded, -rng.uniform(0.5, 1.0, n), -UNUSED)
    ub = np.where(bounded, rng.uniform(0.5, 1.0, n), UNUSED)
    levels = [Level((WeightedTask(Task.bounds("limits", n, range(n), lb, ub)),))]
    for k, m in enumerate(sizes):
        A = rng.standard_normal((m, n)) / np.sqrt(n)
        target = rng.uniform(-0.9, 0.9, m) * np.abs(A).sum(axis=1)  # near what the bounds allow: levels conflict
        if k == len(sizes) - 1:
            levels.append(Level((WeightedTask(Task.equality(f"track{k}", A, target)),)))
            continue
        ineq = rng.random(m) < 0.5
        width = rng.uniform(0.05, 0.3, m)
        levels.append(Level((WeightedTask(Task(f"rows{k}", A, np.where(ineq, target - width, target),
                                                np.where(ineq, target + width, target))),)))
    return Hierarchy({"x": n}, levels)


class DaqpHierarchy:
    """DAQP's hierarchical mode on :func:`whole_body`'s levels."""

    def __init__(self, h: Hierarchy) -> None:
        bounds = h.levels[0].entries[0].task
        rows = [level.stacked for level in h.levels[1:]]
        self.n = h.n
        self.A = np.ascontiguousarray(np.vstack([r[0] for r in rows]))
        self.bu = np.concatenate([bounds.upper] + [r[2] for r in rows])
        self.bl = np.concatenate([bounds.lower] + [r[1] for r in rows])
        self.break_points = np.cumsum([h.n] + [r[0].shape[0] for r in rows]).astype(np.intc)
        self.sense = np.zeros(self.bu.size, dtype=c_int)
        self.model: daqp.Model | None = None

    def cold(self) -> np.ndarray:
        """A new workspace: setup, raw least-squares weights, solve."""
        m = daqp.Model()
        m.setup(np.eye(self.n), np.zeros(self.n), self.A, self.bu, self.bl, self.sense, break_points=self.break_points)
        rho = np.full(self.bu.size, m.settings["rho_soft"])
        m.soft_weights(rho_l=rho, rho_u=rho)
        m.update(sense=self.sense)
        x, _, flag, _ = m.solve()
        self.model = m
        return np.array(x) if flag > 0 else None

    def hot(self) -> np.ndarray:
        """The last workspace again, its bounds rewritten (what a loop would do each step)."""
        self.model.update(bupper=self.bu, blower=self.bl)
        x, _, flag, _ = self.model.solve()
        return np.array(x) if flag > 0 else None
