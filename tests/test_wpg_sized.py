"""WPG-like hierarchies of benchmark size (n = 40, 80: a 2-D point mass with jerk inputs, hard
jerk bounds and CoP-in-support rows, then velocity tracking / CoP centring): every backend and
both methods against the independent reference.  The infeasible variant asks the CoP to jump
to far feet at once, which the jerk bounds forbid: a conflicting inequality level with flat
directions, where regularised active-set solves need a small proximal weight."""

import sys
from pathlib import Path

import pytest

from humoto_cli import Hierarchy, Level, Task, WeightedTask
from humoto_cli.solvers import BACKEND_NAMES, Solver
from reference import cascade_slacks, lexicographic_mismatch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from bench_solve import hierarchy  # noqa: E402  (the benchmark's problem generator)


def infeasible_variant(h: Hierarchy) -> Hierarchy:
    """The same hierarchy with the support rows shifted 0.3 m away from the CoM's start."""
    hard = h.levels[0]
    jerk, support = hard.entries
    far = Task(support.task.name, support.task.A, support.task.lower + 0.3, support.task.upper + 0.3)
    return Hierarchy(h.variables, [Level((jerk, WeightedTask(far))), *h.levels[1:]])


CASES = [(n, levels, feasible) for n in (40, 80) for levels in (2, 3) for feasible in (True, False)]


@pytest.mark.parametrize("n,levels,feasible", CASES)
def test_backends_match_the_reference(n, levels, feasible):
    h = hierarchy(n, levels, seed=n + levels)
    if not feasible:
        h = infeasible_variant(h)
    ref = cascade_slacks(h)
    assert (ref[0] < 1e-9) == feasible
    for backend in BACKEND_NAMES:
        s = Solver("lexicographic", backend).solve(h)
        assert s.status.value == "optimal", (backend, s.message)
        assert lexicographic_mismatch(s.objectives, ref) is None, (backend, lexicographic_mismatch(s.objectives, ref))
        if levels == 2:
            q = Solver("qp", backend).solve(h)
            if feasible:
                assert q.status.value == "optimal" and lexicographic_mismatch(q.objectives, ref) is None, backend
            else:
                assert q.status.value == "infeasible", backend
                assert q.objectives[0] == pytest.approx(ref[0], rel=1e-6)
