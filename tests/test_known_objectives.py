"""The objectives a solver hands to its :class:`Solution` (``Solution.evaluate(...,
objectives=...)``): the one-QP fast path of the lexicographic solver knows level 1's to the
bit when level 1's rows are the bounds (gain 1) and the answer lies inside them; they must
be what the levels' own sums of weighted squared violations (:meth:`Level.objective`, manual
2.2) and a solution evaluated from ``chi`` alone give, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from humoto_cli import Hierarchy, Task
from humoto_cli.core.hierarchy import Solution, Status
from humoto_cli.solvers import Solver


def _box_fit(rng, half_width: float) -> Hierarchy:
    """Level 1: ``|x_i| <= half_width`` (the identity's rows); level 2: a weighted fit ``A x = b``."""
    n = 6
    A, b = rng.normal(size=(9, n)), rng.normal(size=9)
    box = Task("box", np.eye(n), -np.full(n, half_width), np.full(n, half_width))
    return Hierarchy.build({"x": n}, [[box], [(Task("fit", A, b, b), 2.0)]])


@pytest.mark.parametrize("half_width", [100.0, 0.2])  # the box loose (answer inside), tight (bounds active)
def test_the_solver_s_objectives_are_the_levels_objectives_to_the_bit(half_width):
    rng = np.random.default_rng(11)
    for _ in range(5):
        h = _box_fit(rng, half_width)
        sol = Solver("lexicographic", "daqp").solve(h)
        assert sol.status == Status.OPTIMAL
        fresh = Solution.evaluate(h, sol.chi, Status.OPTIMAL, active_tol=1e-9)
        assert sol.objectives == fresh.objectives
        assert sol.objectives[1] == pytest.approx(h.levels[1].objective(sol.chi), rel=1e-13, abs=0.0)
        assert sol.objectives[0] == h.levels[0].objective(sol.chi)
        if half_width > 1.0:  # level 1's objective was handed: no product of level 1's rows made for it
            assert sol.objectives[0] == 0.0 and sol._values[0] is None
        assert [lv.objective for lv in sol.levels] == fresh.objectives


def test_objectives_handed_are_kept_the_others_computed():
    rng = np.random.default_rng(12)
    h = _box_fit(rng, 0.2)
    chi = rng.normal(size=6)
    fresh = Solution.evaluate(h, chi, Status.OPTIMAL, active_tol=1e-9).objectives
    given = Solution.evaluate(h, chi, Status.OPTIMAL, active_tol=1e-9, objectives=[fresh[0], None])
    assert given.objectives == fresh
    assert Solution.evaluate(h, chi, Status.OPTIMAL, active_tol=1e-9, objectives=list(fresh)).objectives == fresh
