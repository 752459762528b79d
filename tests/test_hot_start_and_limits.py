"""Hot starting (manual 2.5.1), the active set out, early termination (2.5.3)."""

import numpy as np
import pytest

from humoto_cli import Activation, Hierarchy, Task
from humoto_cli.solvers import BACKEND_NAMES, Solver


def boxed_least_squares(seed: int = 3, n: int = 40, shift: float = 0.0) -> Hierarchy:
    """|x_i| <= 1 hard, then A x = b with b large: about a third of the bounds end active."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    b = 5 * rng.standard_normal(n) + shift
    return Hierarchy.build({"x": n}, [[Task.bounds("box", n, range(n), -1, 1)], [Task.equality("ls", A, b)]])


@pytest.mark.parametrize("method", ["qp", "lexicographic"])
def test_active_set_guess_saves_iterations(method):
    h = boxed_least_squares()
    cold = Solver(method, "daqp").solve(h)
    warm = Solver(method, "daqp").solve(h, active_set_guess=cold.active_set)
    assert cold.iterations >= 10
    assert warm.iterations <= 2
    np.testing.assert_allclose(warm.chi, cold.chi, atol=1e-12)


@pytest.mark.parametrize("method", ["qp", "lexicographic"])
def test_solution_guess_saves_iterations(method):
    h = boxed_least_squares()
    cold = Solver(method, "daqp").solve(h)
    warm = Solver(method, "daqp").solve(h, guess=cold.chi)
    assert warm.iterations <= 2
    np.testing.assert_allclose(warm.chi, cold.chi, atol=1e-12)


@pytest.mark.parametrize("method", ["qp", "lexicographic"])
def test_reused_solver_warm_starts_the_next_step(method):
    """The MPC situation: the same structure with new numbers, solved by the same object."""
    solver = Solver(method, "daqp")
    first = solver.solve(boxed_least_squares(shift=0.0))
    nxt = boxed_least_squares(shift=0.05)
    warm = solver.solve(nxt)
    cold = Solver(method, "daqp").solve(nxt)
    assert warm.iterations < cold.iterations
    np.testing.assert_allclose(warm.chi, cold.chi, atol=1e-10)
    assert first.status.value == "optimal"


@pytest.mark.parametrize("backend", BACKEND_NAMES)
def test_active_set_out_matches_the_solution(backend):
    h = boxed_least_squares()
    s = Solver("lexicographic", backend).solve(h)
    x = s.chi
    expected = [Activation.LOWER if xi <= -1 + 1e-7 else Activation.UPPER if xi >= 1 - 1e-7 else Activation.INACTIVE for xi in x]
    assert s.active_set["box"] == expected
    assert s.active_set["ls"] == [Activation.EQUALITY] * 40
    assert sum(a != Activation.INACTIVE for a in expected) >= 5


def test_iteration_limit_returns_the_last_completed_level():
    """Level 1 (satisfied at the start, no QP) completes; level 2 needs more than one
    iteration: the answer is the point after level 1, with status max_iterations."""
    h = boxed_least_squares()
    s = Solver("lexicographic", "daqp").solve(h, max_iterations=1)
    assert s.status.value == "max_iterations"
    assert s.objectives[0] == 0.0  # optimal for the completed level
    np.testing.assert_array_equal(s.chi, np.zeros(40))


@pytest.mark.parametrize("backend", ["daqp", "proxsuite", "piqp", "clarabel"])
def test_iteration_limit_is_honest_on_every_backend(backend):
    s = Solver("qp", backend).solve(boxed_least_squares(), max_iterations=1)
    assert s.status.value == "max_iterations"


def test_time_limit():
    h = boxed_least_squares()
    s = Solver("lexicographic", "daqp").solve(h, time_limit=1e-9)
    assert s.status.value == "time_limit"
    full = Solver("lexicographic", "daqp").solve(h, time_limit=60.0)
    assert full.status.value == "optimal"


def test_a_warm_daqp_solve_stopped_by_the_iteration_cap_is_not_run_again():
    """A solve from DAQP's kept working set (no guess: as the loop's steps on a kept Hessian
    are) that reaches the caller's iteration cap stops there: it is not retried from an
    empty working set, which would spend the cap twice (found by the review of issue 13)."""
    from humoto_cli.solvers.backends.daqp_backend import DaqpBackend
    from humoto_cli.solvers.qp import QP

    rng = np.random.default_rng(0)
    n = 12
    B = rng.standard_normal((20, n))
    H = B.T @ B + np.eye(n)
    C = rng.standard_normal((8, n))
    be = DaqpBackend()
    first = QP(H, rng.standard_normal(n), C, -np.ones(8), np.ones(8), -np.ones(n), np.ones(n), kept_H=True)
    assert be.solve(first).status.value == "optimal"
    second = QP(H, 50 * rng.standard_normal(n), C, -0.1 * np.ones(8), 0.1 * np.ones(8), -np.ones(n), np.ones(n), kept_H=True)
    res = be.solve(second, max_iter=1)
    assert res.status.value == "max_iterations" and res.iterations <= 1, res.iterations
