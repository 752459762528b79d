"""Tasks: sparsity and bound types detected from the rows (manual 2.5.2.2), violations (2.2)."""

import itertools

import numpy as np
import pytest

from humoto_cli import BoundType, Hierarchy, Level, Sparsity, Task, WeightedTask
from humoto_cli.core.task import violation

N = 6
BODIES = {
    Sparsity.DENSE: np.arange(1.0, 13.0).reshape(2, N),
    Sparsity.SEGMENT: np.array([[0, 1.0, 2.0, 0, 0, 0], [0, 3.0, 0, 4.0, 0, 0]]),
    Sparsity.WEIGHTED: np.array([[0, 2.0, 0, 0, 0, 0], [0, 0, 0, 0, -0.5, 0]]),
    Sparsity.SELECTION: np.array([[0, 0, 1.0, 0, 0, 0], [1.0, 0, 0, 0, 0, 0]]),
}
BOUNDS = {
    BoundType.ZERO: (0.0, 0.0),
    BoundType.EQUAL: ([1.0, -2.0], [1.0, -2.0]),
    BoundType.LOWER: ([1.0, -2.0], np.inf),
    BoundType.UPPER: (-np.inf, [1.0, -2.0]),
    BoundType.BOTH: ([-1.0, -np.inf], [1.0, 3.0]),
}


@pytest.mark.parametrize("sparsity,bound", list(itertools.product(BODIES, BOUNDS)))
def test_all_twenty_types_are_detected(sparsity, bound):
    lo, hi = BOUNDS[bound]
    t = Task("t", BODIES[sparsity], lo, hi)
    assert t.sparsity == sparsity
    assert t.bound_type == bound
    assert t.is_simple == (sparsity in (Sparsity.WEIGHTED, Sparsity.SELECTION))


def test_segment_is_the_smallest_column_range():
    assert Task("t", BODIES[Sparsity.SEGMENT], 0, 0).segment == (1, 3)


def test_repeated_column_is_not_a_selection():
    A = np.zeros((2, N))
    A[0, 1] = A[1, 1] = 1.0
    assert Task("t", A, 0, 0).sparsity == Sparsity.SEGMENT


def test_violation_is_signed_distance_to_the_interval():
    # (2.2): lower <= A chi - v <= upper with the least |v|
    lo, hi = np.array([-1.0, -1.0, -1.0, 2.0]), np.array([1.0, 1.0, np.inf, 2.0])
    r = np.array([0.5, 3.0, -4.0, 1.5])
    np.testing.assert_array_equal(violation(r, lo, hi), [0.0, 2.0, -3.0, -0.5])
    v = violation(r, lo, hi)
    assert np.all(lo <= r - v) and np.all(r - v <= hi)


def test_level_objective_is_weighted_sum_of_squared_violations():
    a = Task.equality("a", [[1.0, 0.0]], 1.0)
    b = Task("b", [[0.0, 1.0]], -np.inf, 0.0)
    level = Level((WeightedTask(a, 3.0), WeightedTask(b, 0.5)))
    chi = np.array([3.0, 2.0])
    assert level.objective(chi) == pytest.approx(3.0 * 2.0**2 + 0.5 * 2.0**2)


@pytest.mark.parametrize("lo,hi,msg", [(2.0, 1.0, "lower"), (np.inf, np.inf, "inf"), (np.nan, 1.0, "NaN")])
def test_ill_defined_tasks_are_rejected(lo, hi, msg):
    with pytest.raises(ValueError, match=msg):
        Task("t", [[1.0]], lo, hi)


def test_hierarchy_rejects_a_task_used_twice_and_wrong_width():
    t = Task.equality("t", [[1.0, 0.0]], 0.0)
    with pytest.raises(ValueError, match="used twice"):
        Hierarchy.build({"x": 2}, [[t], [t]])
    with pytest.raises(ValueError, match="columns"):
        Hierarchy.build({"x": 3}, [[t]])
