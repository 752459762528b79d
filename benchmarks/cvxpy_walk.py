"""The walking MPC of a step written with cvxpy, as a Python user would: one problem with
DPP parameters per size of the step (the decision vector grows and shrinks with the
footsteps in the horizon), compiled once, then solved by Clarabel with the step's numbers.

Two levels as one QP: level 1 hard (``lo <= M x <= hi``: CoP and footstep bounds), level 2
the weighted least squares of tracking (``sum w (M x - b)^2``), the same matrices hmt's
hierarchy holds at that step.
"""

from __future__ import annotations

import time

import cvxpy as cp
import numpy as np

BIG = 1e6  # an infinite side of a hard row (DPP parameters must be finite)


class CvxpyWalk:
    def __init__(self) -> None:
        self.problems: dict[tuple[int, int, int], tuple] = {}
        self.compile_s = 0.0

    def _problem(self, n: int, m1: int, m2: int):
        key = (n, m1, m2)
        if key not in self.problems:
            x = cp.Variable(n)
            M1, lo, hi = cp.Parameter((m1, n)), cp.Parameter(m1), cp.Parameter(m1)
            M2, b = cp.Parameter((m2, n)), cp.Parameter(m2)
            problem = cp.Problem(cp.Minimize(cp.sum_squares(M2 @ x - b)), [M1 @ x >= lo, M1 @ x <= hi])
            assert problem.is_dpp()
            self.problems[key] = (problem, x, (M1, lo, hi, M2, b), [True])
        return self.problems[key]

    def solve(self, hierarchy) -> tuple[np.ndarray, float]:
        """The step's answer and the wall time of setting the parameters and solving (NaN for
        the first solve of each size, which compiles: counted in :attr:`compile_s` instead)."""
        (M1, lo, hi, _), (M2, b, _, w) = (level.stacked for level in hierarchy.levels)
        problem, x, params, first = self._problem(M1.shape[1], M1.shape[0], M2.shape[0])
        t0 = time.perf_counter()
        root = np.sqrt(w)
        for p, value in zip(params, (M1, np.clip(lo, -BIG, BIG), np.clip(hi, -BIG, BIG), root[:, None] * M2, root * b)):
            p.value = value
        problem.solve(solver=cp.CLARABEL)
        dt = time.perf_counter() - t0
        if first[0]:
            first[0] = False
            self.compile_s += dt
            return x.value, float("nan")
        return x.value, dt
