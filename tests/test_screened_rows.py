"""Level-1 rows that turn from solve to solve (Pepper's body offset bounds: a box in the
base frame, rows ``R(θ)ᵀ U``) in the one-QP fast path: a turned row that holds strictly at
the start is given to the backend as its old row without bounds (so that DAQP keeps its
``A``), the answer checked against the true rows and the QP solved again when one fails.

Truth: the general path of the same solver (``Workspace(shortcuts=False)``, every level by
its own QP) on each hierarchy alone, and the rows' own values at the answer."""

import numpy as np

from humoto_cli import Hierarchy, Level, Task, WeightedTask
from humoto_cli.core.hierarchy import Status
from humoto_cli.solvers import Solver
from test_solver_shortcuts import general_solver

N = 6  # variables: a 2-vector r = U x bounded in a turning frame, and four others
U = np.array([[1.0, 0.5, 0.0, 0.2, 0.0, 0.0], [0.0, 1.0, 0.3, 0.0, 0.1, 0.0]])
BOX = (np.array([-0.06, -0.03]), np.array([0.06, 0.03]))  # m, the frame's box (as Pepper's body offset)


def turned(theta: float, target: np.ndarray) -> Hierarchy:
    """Level 1: bounds |x| <= 1, a fixed general row, the box on ``R(θ)ᵀ U x``; level 2:
    ``x = target`` (a regular Hessian: a unique answer)."""
    c, s = np.cos(theta), np.sin(theta)
    rows = np.array([[c, s], [-s, c]]) @ U
    bounds = Task("bounds", np.eye(N), -np.ones(N), np.ones(N))
    fixed = Task("fixed", np.ones((1, N)), np.array([-2.0]), np.array([2.0]))
    box = Task("box", rows, *BOX)
    goal = Task("goal", np.eye(N), target, target)
    return Hierarchy({"x": N}, [Level((WeightedTask(bounds, 1.0), WeightedTask(fixed, 1.0), WeightedTask(box, 1.0))),
                                Level((WeightedTask(goal, 1.0),))])


def test_turned_rows_give_the_answer_of_the_true_rows():
    """Inside the box at first (the turned rows are screened: the backend keeps the first
    step's rows), then a target outside it (a screened row fails at the answer: the QP is
    solved again with the true rows, the box active; while active at the start a row is not
    screened), then inside again (the first step from an active start gives the true rows,
    the next screens them)."""
    rng = np.random.default_rng(3)
    inside = 0.01 * rng.standard_normal(N)
    outside = inside + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])  # |(U x)_x| beyond 0.06 whatever the heading
    solver, first, x = Solver("lexicographic", "daqp"), None, None
    for k, target in enumerate([inside] * 4 + [outside] * 3 + [inside] * 3):
        h = turned(0.03 * k, target)
        sol = solver.solve(h, guess=x)
        ref = general_solver().solve(h)
        assert sol.status is Status.OPTIMAL and ref.status is Status.OPTIMAL
        np.testing.assert_allclose(sol.chi, ref.chi, atol=1e-10, rtol=0)
        r = h.levels[0].entries[2].task.A @ sol.chi
        assert np.all(r >= BOX[0] - 1e-12) and np.all(r <= BOX[1] + 1e-12)
        active = np.isclose(r, BOX[0], atol=1e-12) | np.isclose(r, BOX[1], atol=1e-12)
        assert active.any() == (4 <= k < 7), k
        kept = solver.workspace.rows[-2:]  # the box's rows the backend was given
        if first is None:
            first = kept.copy()
        if k in (1, 2, 3):  # turned, inside: screened, the backend keeps the first step's rows
            np.testing.assert_array_equal(kept, first)
        if 4 <= k < 8:  # active at the answer (k = 4: after the screened QP failed) or at the start: the true rows
            np.testing.assert_array_equal(kept, h.levels[0].entries[2].task.A)
        if k in (8, 9):  # from an inside start again: screened, the backend keeps the rows of k = 7
            np.testing.assert_array_equal(kept, turned(0.03 * 7, target).levels[0].entries[2].task.A)
        x = sol.chi


def test_a_row_active_at_the_last_answer_screened_at_the_next():
    """The box active at the last answer, the next hierarchy turned by 0.8 rad with a target
    inside: the row holds with a margin at the start and is screened although DAQP's working
    set of the last solve holds it; the answer is the true rows' all the same."""
    rng = np.random.default_rng(3)
    inside = 0.01 * rng.standard_normal(N)
    outside = inside + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
    solver, x, screened = Solver("lexicographic", "daqp"), None, []
    for theta, target in [(0.0, inside), (0.01, outside), (0.02, outside), (0.82, inside), (1.62, inside)]:
        h = turned(theta, target)
        sol = solver.solve(h, guess=x)
        assert sol.status is Status.OPTIMAL
        np.testing.assert_allclose(sol.chi, general_solver().solve(h).chi, atol=1e-10, rtol=0)
        screened.append(not np.array_equal(solver.workspace.rows[-2:], h.levels[0].entries[2].task.A))
        x = sol.chi
    assert screened == [False, False, False, True, True]
