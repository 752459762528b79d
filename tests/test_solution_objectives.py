"""``Solution.objectives`` (computed from ``chi`` when first read) against each level's own
sum of its tasks' weighted squared violations (:meth:`Level.objective`, manual 2.2), for
levels whose rows are all equalities or not, told so or not (:meth:`Level.stacked_rows`)."""

from __future__ import annotations

import numpy as np
import pytest

from humoto_cli import Hierarchy, Level, Task
from humoto_cli.core.hierarchy import Solution, Status


def _levels(rng, told: bool) -> tuple[Level, ...]:
    """An inequality level (some rows violated at a random point), an equality level and a
    mixed one, of 5 variables; stacked with ``equalities`` said (``told``) or left unknown."""
    n, out = 5, []
    for kind in ("inequalities", "equalities", "mixed"):
        m = 7
        M = rng.normal(size=(m, n))
        lo = rng.normal(size=m)
        hi = lo if kind == "equalities" else lo + rng.uniform(0.0, 0.5, size=m)
        if kind == "mixed":
            hi = hi.copy()
            hi[:3] = lo[:3]
        w = np.repeat([2.0, 0.5], [3, m - 3])
        spans = (("a", 2.0, slice(0, 3)), ("b", 0.5, slice(3, m)))
        equalities = (kind == "equalities") if told else None
        out.append(Level.stacked_rows(M, lo, hi, w, spans, equalities))
    return tuple(out)


@pytest.mark.parametrize("told", [True, False])
def test_objectives_are_the_levels_weighted_squared_violations(told):
    rng = np.random.default_rng(3)
    levels = _levels(rng, told)
    h = Hierarchy.trusted({"x": 5}, levels)
    for _ in range(5):
        chi = rng.normal(size=5) * 3
        sol = Solution.evaluate(h, chi, Status.OPTIMAL, active_tol=1e-9)
        expected = [lv.objective(chi) for lv in levels]
        assert np.allclose(sol.objectives, expected, rtol=1e-13, atol=0.0)
        assert sol.objectives[0] > 0 and sol.objectives[1] > 0  # (rows violated on both kinds)


def test_an_equality_level_s_violation_is_the_same_told_or_not():
    rng = np.random.default_rng(4)
    told, unknown = _levels(rng, True), _levels(np.random.default_rng(4), False)
    chi = rng.normal(size=5)
    a = Solution.evaluate(Hierarchy.trusted({"x": 5}, told), chi, Status.OPTIMAL, active_tol=1e-9)
    b = Solution.evaluate(Hierarchy.trusted({"x": 5}, unknown), chi, Status.OPTIMAL, active_tol=1e-9)
    assert a.objectives == b.objectives  # bit for bit: r - clip(r, lo, lo) is r - lo
    for la, lb in zip(a.levels, b.levels):
        for name in la.tasks:
            assert np.array_equal(la.tasks[name].violation, lb.tasks[name].violation)


def test_levels_built_from_tasks():
    rng = np.random.default_rng(5)
    A, b = rng.normal(size=(4, 3)), rng.normal(size=4)
    h = Hierarchy.build({"x": 3}, [[Task("box", np.eye(3), -np.ones(3) * 0.1, np.ones(3) * 0.1)], [(Task("fit", A, b, b), 3.0)]])
    chi = np.array([0.5, -0.05, -0.3])
    sol = Solution.evaluate(h, chi, Status.OPTIMAL, active_tol=1e-9)
    assert np.allclose(sol.objectives, [0.4 ** 2 + 0.2 ** 2, 3.0 * np.sum((A @ chi - b) ** 2)], rtol=1e-14, atol=0.0)
