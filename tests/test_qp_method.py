"""Method ``qp`` (manual 2.4): equal to ``lexicographic`` when level 1 is feasible, status
``infeasible`` (never an approximation) when it is not — on every backend."""

import numpy as np
import pytest

from humoto_cli import Hierarchy, Level, Task, WeightedTask
from humoto_cli.solvers import BACKEND_NAMES, Solver
from random_hierarchies import random_task
from reference import lexicographic_mismatch


def two_level(seed: int, feasible: bool) -> Hierarchy:
    """Level 1: rows that hold at a random point (equalities through it, inequalities and
    bounds around it), plus, when ``feasible`` is False, a conflicting pair.  Level 2:
    random tasks of every kind."""
    rng = np.random.default_rng(1000 + seed)
    n = int(rng.integers(2, 25))
    x0 = rng.normal(0, 1, n)
    hard = []
    m = int(rng.integers(0, n))
    if m:
        E = rng.standard_normal((m, n))
        hard.append(Task.equality("through", np.vstack([E, E[:1]]), np.concatenate([E @ x0, E[:1] @ x0])))
    G = rng.standard_normal((int(rng.integers(1, 2 * n)), n))
    hard.append(Task("around", G, G @ x0 - rng.uniform(0, 1, G.shape[0]), G @ x0 + rng.uniform(0, 1, G.shape[0])))
    idx = rng.choice(n, size=int(rng.integers(1, n + 1)), replace=False)
    hard.append(Task.bounds("box", n, idx, x0[idx] - rng.uniform(0, 1, idx.size), x0[idx] + rng.uniform(0, 1, idx.size)))
    if not feasible:
        a = rng.standard_normal((1, n))
        hard.append(Task("conflict", np.vstack([a, a]), [1.0, -np.inf], [np.inf, -1.0]))
    kinds = ("equality", "low_rank", "lower", "two_sided", "bounds", "segment")
    soft = [WeightedTask(random_task(rng, f"soft{k}", n, kinds[int(rng.integers(len(kinds)))]), float(10 ** rng.uniform(-2, 2)))
            for k in range(int(rng.integers(1, 4)))]
    return Hierarchy({"x": n}, [Level(tuple(WeightedTask(t) for t in hard)), Level(tuple(soft))])


@pytest.mark.parametrize("backend", BACKEND_NAMES)
@pytest.mark.parametrize("seed", range(40))
def test_qp_equals_lexicographic_when_level_1_is_feasible(seed, backend):
    h = two_level(seed, feasible=True)
    lex = Solver("lexicographic", "piqp").solve(h)
    qp = Solver("qp", backend).solve(h)
    assert qp.status.value == "optimal", qp.message
    assert lex.objectives[0] < 1e-10
    assert lexicographic_mismatch(qp.objectives, lex.objectives) is None


@pytest.mark.parametrize("backend", BACKEND_NAMES)
@pytest.mark.parametrize("seed", range(15))
def test_qp_reports_an_infeasible_level_1(seed, backend):
    h = two_level(seed, feasible=False)
    s = Solver("qp", backend).solve(h)
    assert s.status.value == "infeasible", (s.status, s.message)
    # the point returned is level 1's least-violation point, as lexicographic finds it
    lex = Solver("lexicographic", "piqp").solve(h)
    assert s.objectives[0] == pytest.approx(lex.objectives[0], rel=1e-6, abs=1e-9)


def test_inconsistent_equalities_are_infeasible():
    t = Task.equality("eq", [[1.0, 1.0], [2.0, 2.0]], [1.0, 3.0])
    reg = Task.equality("reg", np.eye(2), 0.0)
    s = Solver("qp", "daqp").solve(Hierarchy.build({"x": 2}, [[t], [reg]]))
    assert s.status.value == "infeasible"


def test_qp_needs_two_levels():
    t = Task.equality("t", [[1.0]], 0.0)
    with pytest.raises(ValueError, match="exactly two levels"):
        Solver("qp", "daqp").solve(Hierarchy.build({"x": 1}, [[t]]))
