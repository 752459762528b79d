"""The solver's shortcuts against independent truth (issue 13).

* a hot start from an active set: the candidate answer of that active set, certified level
  by level with no QP (humoto_cli/solvers/hot_start.py), or the normal solve from the first
  level it does not certify;
* a cold start with DAQP: the active set of DAQP's hierarchical mode, certified the same way;
* a two-level hierarchy whose level 1 is hard constraints: one QP;
* Hessians and factorisations reused while their numbers repeat.

Truth is the independent reference cascade of tests/reference.py (PIQP / Clarabel over the
full decision space), the general path of the same solver (``Workspace(shortcuts=False)``:
every level by its own QP), and method ``qp``.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from humoto_cli import Activation, Hierarchy, Level, Task, WeightedTask
from humoto_cli.core.hierarchy import Solution, Status
from humoto_cli.solvers import Solver
from humoto_cli.solvers.lexicographic import Workspace
from random_hierarchies import random_hierarchy
from reference import cascade_slacks, lexicographic_mismatch
from reference_cache import reference_b
from test_hot_start_and_limits import boxed_least_squares

sys.path.append(str(Path(__file__).resolve().parents[1] / "benchmarks"))  # hierarchies.py
from hierarchies import SHAPES, UNUSED, whole_body  # noqa: E402

TIGHT = dict(atol=1e-9, rtol=1e-8)  # objectives of two exact answers


def general_solver(backend: str = "daqp") -> Solver:
    """The general path: every level solved by its own QP, no shortcut."""
    s = Solver("lexicographic", backend)
    s.workspace = Workspace(shortcuts=False)
    return s


def perturbed(h: Hierarchy, seed: int, eps: float) -> Hierarchy:
    """``h`` with every bound moved by ``eps`` times a standard normal (the same rows)."""
    rng = np.random.default_rng(seed)
    levels = []
    for level in h.levels:
        entries = []
        for e in level.entries:
            t = e.task
            d = eps * rng.standard_normal(t.n_rows)
            entries.append(WeightedTask(Task(t.name, t.A, t.lower + d, t.upper + d), e.weight))
        levels.append(Level(tuple(entries)))
    return Hierarchy(h.variables, levels)


def reference(h: Hierarchy) -> list[float]:
    """The reference cascade's objectives; whole_body's unused bounds (+-1e12, never active)
    are given to it as infinite (interior-point codes do not converge with them)."""
    levels = []
    for level in h.levels:
        entries = []
        for e in level.entries:
            t = e.task
            lo = np.where(t.lower <= -UNUSED, -np.inf, t.lower)
            hi = np.where(t.upper >= UNUSED, np.inf, t.upper)
            entries.append(WeightedTask(Task(t.name, t.A, lo, hi), e.weight))
        levels.append(Level(tuple(entries)))
    return cascade_slacks(Hierarchy(h.variables, levels))


# -- hot starts ------------------------------------------------------------------------
@pytest.mark.parametrize("n,sizes", SHAPES)
@pytest.mark.parametrize("seed", [0, 1])
def test_a_hot_start_from_the_answer_needs_no_qp_and_equals_the_reference(n, sizes, seed):
    h = whole_body(n, sizes, seed)
    cold = general_solver().solve(h)
    hot = Solver().solve(h, guess=cold.chi, active_set_guess=cold.active_set)
    if cold.status == Status.OPTIMAL:
        # two levels (bounds, then least squares) are one QP, warm started by the active set
        assert hot.status == Status.OPTIMAL and hot.iterations <= (2 if len(sizes) == 1 else 0), hot.message
        assert lexicographic_mismatch(hot.objectives, cold.objectives, **TIGHT) is None
        np.testing.assert_allclose(hot.chi, cold.chi, atol=1e-9)  # these hierarchies have one answer
    if hot.status == Status.OPTIMAL:  # (the general path leaves one of these uncertified)
        ref = reference(h)
        assert lexicographic_mismatch(hot.objectives, ref) is None, lexicographic_mismatch(hot.objectives, ref)


@pytest.mark.parametrize("seed", range(0, 300, 3))
def test_hot_starts_equal_cold_solves_on_random_hierarchies(seed):
    """From the cold answer's own active set (the candidate is certified, or the solve goes
    on from the first level it is not), and from it on perturbed bounds (the guess is then
    partly wrong): equal to a cold solve of the general path and to the reference."""
    h = random_hierarchy(seed)
    cold = general_solver().solve(h)
    assert cold.status == Status.OPTIMAL
    hot = Solver().solve(h, guess=cold.chi, active_set_guess=cold.active_set)
    assert hot.status == Status.OPTIMAL, hot.message
    assert lexicographic_mismatch(hot.objectives, cold.objectives, **TIGHT) is None
    ref = reference_b(seed)
    if ref is not None:
        assert lexicographic_mismatch(hot.objectives, list(ref)) is None
    for eps in (1e-3, 0.3):
        hp = perturbed(h, seed, eps)
        truth = general_solver().solve(hp)
        if truth.status != Status.OPTIMAL:
            continue
        moved = Solver().solve(hp, guess=cold.chi, active_set_guess=cold.active_set)
        assert moved.status == Status.OPTIMAL, moved.message
        assert lexicographic_mismatch(moved.objectives, truth.objectives, **TIGHT) is None, (eps, moved.objectives, truth.objectives)


def test_a_wrong_guess_falls_back_to_the_normal_solve():
    """Every bound guessed at its upper side: the candidate fails its certificate at level 1
    or 2, and the answer is still the cold one."""
    h = whole_body(60, (20, 66), 0)
    cold = general_solver().solve(h)
    wrong = {name: [Activation.UPPER if a != Activation.EQUALITY else a for a in acts]
             for name, acts in cold.active_set.items()}
    hot = Solver().solve(h, guess=cold.chi, active_set_guess=wrong)
    assert hot.status == Status.OPTIMAL and hot.iterations > 0
    assert lexicographic_mismatch(hot.objectives, cold.objectives, **TIGHT) is None


def test_a_reused_solver_reuses_the_factorisation_and_stays_exact():
    """The same rows with new right-hand sides, solved hot by one solver (the factorisation
    of the working rows is reused when the active set repeats) and by fresh general-path
    solvers: the same answers."""
    solver = Solver()
    h = whole_body(88, (33, 3, 2, 97), 0)
    previous = solver.solve(h)
    for k in range(6):
        hk = perturbed(h, 100 + k, 1e-4 * (k + 1))
        hot = solver.solve(hk, guess=previous.chi, active_set_guess=previous.active_set)
        truth = general_solver().solve(hk)
        assert hot.status == Status.OPTIMAL
        assert lexicographic_mismatch(hot.objectives, truth.objectives, **TIGHT) is None
        np.testing.assert_allclose(hot.chi, truth.chi, atol=1e-8)
        previous = hot
    assert solver.workspace.structures, "no factorisation kept"


# -- cold starts ----------------------------------------------------------------------
@pytest.mark.parametrize("n,sizes", SHAPES)
def test_a_cold_start_equals_the_general_path_and_the_reference(n, sizes):
    h = whole_body(n, sizes, 2)
    cold = Solver().solve(h)
    assert cold.status == Status.OPTIMAL, cold.message
    general = general_solver().solve(h)
    if general.status == Status.OPTIMAL:
        assert lexicographic_mismatch(cold.objectives, general.objectives, **TIGHT) is None
    ref = reference(h)
    assert lexicographic_mismatch(cold.objectives, ref) is None


# -- one QP ---------------------------------------------------------------------------
def two_level(seed: int, general_rows: bool = False, fixed: int = 0) -> Hierarchy:
    """Level 1: bounds on every variable (``fixed`` of them with lo == hi) and, with
    ``general_rows``, inequality rows; level 2: weighted least squares (two tasks)."""
    rng = np.random.default_rng(seed)
    n = 12
    lo = -rng.uniform(0.2, 1.0, n)
    hi = rng.uniform(0.2, 1.0, n)
    hi[:fixed] = lo[:fixed]
    hard = [Task.bounds("box", n, range(n), lo, hi)]
    if general_rows:
        G = rng.standard_normal((5, n))
        hard.append(Task("rows", G, -0.5, 0.5))
    A, B = rng.standard_normal((8, n)), rng.standard_normal((6, n))
    soft = [(Task.equality("track", A, 3 * rng.standard_normal(8)), 1.0),
            (Task.equality("smooth", B, rng.standard_normal(6)), 0.1)]
    return Hierarchy.build({"x": n}, [hard, soft])


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("general_rows,fixed", [(False, 0), (False, 3), (True, 0)])
def test_the_one_qp_path_equals_the_general_path_and_method_qp(seed, general_rows, fixed):
    h = two_level(seed, general_rows, fixed)
    one = Solver().solve(h)
    general = general_solver().solve(h)
    qp = Solver("qp").solve(h)
    assert one.status == general.status == qp.status == Status.OPTIMAL
    assert one.iterations > 0  # one QP was solved (the answer is not the start)
    for other in (general, qp):
        assert lexicographic_mismatch(one.objectives, other.objectives, **TIGHT) is None
        np.testing.assert_allclose(one.chi, other.chi, atol=1e-9)  # level 2 is strictly convex here
    assert lexicographic_mismatch(one.objectives, cascade_slacks(h)) is None


@pytest.mark.parametrize("seed", range(6))
def test_general_rows_in_level_1_take_the_one_qp_from_cached_pieces(seed):
    """Level 1 of bounds (3 fixed) and general inequality rows, as the DCM parametrisation's
    walk: when level 1 can hold, the one QP from cached pieces (level 2's Hessian kept in the
    workspace's squares, no level QP) gives the general path's answer; when it cannot
    (seed 1), the general path decides."""
    h = two_level(seed, general_rows=True, fixed=3)
    solver = Solver()
    one = solver.solve(h)
    general = general_solver().solve(h)
    assert one.status == general.status == Status.OPTIMAL
    assert len(solver.workspace.squares) == 1
    assert (not solver.workspace.hessians) == (general.objectives[0] < 1e-12)
    assert lexicographic_mismatch(one.objectives, general.objectives, **TIGHT) is None
    np.testing.assert_allclose(one.chi, general.chi, atol=1e-9)
    assert lexicographic_mismatch(one.objectives, cascade_slacks(h)) is None


@pytest.mark.parametrize("seed", range(6))
def test_several_bounds_on_a_variable_take_the_one_qp_from_cached_pieces(seed):
    """Level 1 bounding variables more than once (Pepper's velocity and acceleration bounds,
    here a box, scaled rows ``g x_j`` with ``g`` of either sign on some of its variables and
    general inequality rows) whose intervals meet: the one QP from cached pieces (no level
    QP) over their intersection gives the general path's answer and the reference's, cold
    and hot started from its own active set."""
    rng = np.random.default_rng(seed)
    h0 = two_level(seed, general_rows=True)
    n = h0.n
    cols = rng.choice(n, 6, replace=False)
    g = rng.choice([-2.0, -0.5, 0.5, 3.0], 6)
    S = np.zeros((6, n))
    S[np.arange(6), cols] = g
    lo, hi = -rng.uniform(0.1, 0.6, 6) * np.abs(g), rng.uniform(0.1, 0.6, 6) * np.abs(g)
    hard = [e.task for e in h0.levels[0].entries] + [Task("scaled", S, lo, hi)]
    h = Hierarchy(h0.variables, [Level(tuple(WeightedTask(t, 1.0) for t in hard)), h0.levels[1]])
    solver = Solver()
    one = solver.solve(h)
    general = general_solver().solve(h)
    assert one.status == general.status == Status.OPTIMAL
    if general.objectives[0] < 1e-12:  # level 1 can hold: the one QP from cached pieces
        assert not solver.workspace.hessians and len(solver.workspace.squares) == 1
    assert lexicographic_mismatch(one.objectives, general.objectives, **TIGHT) is None
    np.testing.assert_allclose(one.chi, general.chi, atol=1e-9)
    assert lexicographic_mismatch(one.objectives, cascade_slacks(h)) is None
    hot = solver.solve(h, guess=one.chi, active_set_guess=one.active_set)
    assert hot.status == Status.OPTIMAL
    np.testing.assert_allclose(hot.chi, general.chi, atol=1e-9)


def test_a_level_2_changing_a_few_columns_updates_its_hessian_exactly():
    """A receding horizon's level 2 whose steps change a few columns (the footsteps' in the
    DCM parametrisation): the Hessian updated from the last step's is ``2 M'WM`` computed
    whole, and the answers are those of fresh solvers."""
    rng = np.random.default_rng(11)
    n, m = 16, 30
    A = rng.standard_normal((m, n))
    w = rng.uniform(0.5, 2.0, m)
    solver = Solver()
    for step in range(10):
        A = A.copy()
        A[:, rng.choice(n, 3, replace=False)] = rng.standard_normal((m, 3))
        b = rng.standard_normal(m)
        h = Hierarchy.build({"x": n}, [[Task.bounds("box", n, range(n), -0.5, 0.5)],
                                       [(Task.equality(f"t{i}", A[i:i + 1], b[i:i + 1]), float(w[i])) for i in range(m)]])
        kept = solver.solve(h)
        fresh = Solver().solve(h)
        assert kept.status == fresh.status == Status.OPTIMAL
        np.testing.assert_allclose(kept.chi, fresh.chi, atol=1e-12)
        M, _, _, wk = h.levels[1].stacked
        H = next(reversed(solver.workspace.squares.values())).H
        np.testing.assert_allclose(H, 2.0 * (M.T * wk) @ M, rtol=1e-13, atol=1e-13 * np.abs(H).max())


def test_an_infeasible_level_1_goes_the_general_way():
    """Two boxes on the same variables that do not meet: level 1 cannot hold, so the
    hierarchy is not one QP; the answer is the least violation of level 1 (the general
    path's), then level 2."""
    n = 4
    h = Hierarchy.build({"x": n}, [[Task.bounds("a", n, range(n), 1.0, 2.0), Task.bounds("b", n, range(n), -2.0, -1.0)],
                                   [Task.equality("track", np.eye(n), np.arange(n, dtype=float))]])
    one = Solver().solve(h)
    general = general_solver().solve(h)
    assert one.status == general.status == Status.OPTIMAL
    assert one.objectives[0] == pytest.approx(8.0)  # each variable 1 away from each box
    assert lexicographic_mismatch(one.objectives, general.objectives, **TIGHT) is None
    assert lexicographic_mismatch(one.objectives, cascade_slacks(h)) is None


def test_repeating_hessians_give_the_answers_of_fresh_solvers():
    """A receding horizon cycles through a few level-2 matrices: one solver (its Hessians and
    DAQP workspaces kept per distinct matrix) and a fresh solver per step agree."""
    rng = np.random.default_rng(7)
    n = 10
    mats = [rng.standard_normal((14, n)) for _ in range(3)]
    solver = Solver()
    for step in range(12):
        A = mats[step % 3]
        h = Hierarchy.build({"x": n}, [[Task.bounds("box", n, range(n), -0.5, 0.5)],
                                       [Task.equality("track", A, 2 * rng.standard_normal(14))]])
        kept = solver.solve(h)
        fresh = Solver().solve(h)
        assert kept.status == fresh.status == Status.OPTIMAL
        np.testing.assert_allclose(kept.chi, fresh.chi, atol=1e-12)
    assert len(solver.workspace.squares) == 3


# -- the answer -----------------------------------------------------------------------
def test_the_lazy_fields_of_a_solution_are_those_computed_eagerly():
    h = boxed_least_squares()
    s = Solver().solve(h)
    assert s.active_set == h.active_set(s.chi, Solver().tolerances.report_active)
    assert s.objectives == [lv.objective(s.chi) for lv in h.levels] or np.allclose(
        s.objectives, [lv.objective(s.chi) for lv in h.levels], rtol=1e-14, atol=0)
    assert s.variables["x"] is not None and np.array_equal(s.variables["x"], s.chi)
    ev = Solution.evaluate(h, s.chi, s.status, active_tol=1e-9, method="m", backend="b")
    for mine, theirs in zip(ev.levels, s.levels):
        assert mine.objective == theirs.objective
        for name in mine.tasks:
            np.testing.assert_array_equal(mine.tasks[name].violation, theirs.tasks[name].violation)
    s.active_set = {"box": []}  # still assignable
    assert s.active_set == {"box": []}
    assert s.to_json()["status"] == "optimal"


def test_active_codes_are_the_active_set_and_work_as_a_guess():
    h = whole_body(60, (20, 66), 1)
    s = Solver().solve(h)
    table = {Activation.LOWER: -1, Activation.INACTIVE: 0, Activation.UPPER: 1, Activation.EQUALITY: 2}
    assert {k: [table[a] for a in v] for k, v in s.active_set.items()} == {k: v.tolist() for k, v in s.active_codes.items()}
    by_list = Solver().solve(h, guess=s.chi, active_set_guess=s.active_set)
    by_codes = Solver().solve(h, guess=s.chi, active_set_guess=s.active_codes)
    assert by_codes.status == by_list.status == Status.OPTIMAL and by_codes.iterations == by_list.iterations == 0
    np.testing.assert_array_equal(by_codes.chi, by_list.chi)


@pytest.mark.parametrize("seed", range(6))
def test_the_iterations_of_a_one_qp_not_taken_are_counted(seed, monkeypatch):
    """Level 1's general rows that cannot all hold (some seeds): the one QP is solved and its
    answer not taken, then the general path solves the levels; the solution's iterations and
    backend time are those of every backend call (found by the review of issue 13: the one
    QP's were dropped)."""
    from humoto_cli.solvers.backends.daqp_backend import DaqpBackend

    calls = []
    solve = DaqpBackend.solve

    def counted(self, qp, **kw):
        res = solve(self, qp, **kw)
        calls.append((res.iterations, res.time_s))
        return res

    monkeypatch.setattr(DaqpBackend, "solve", counted)
    h = two_level(seed, general_rows=True, fixed=3)
    s = Solver().solve(h)
    assert s.status == Status.OPTIMAL and calls
    assert s.iterations == sum(i for i, _ in calls)
    assert s.backend_time_s == pytest.approx(sum(t for _, t in calls), rel=1e-9, abs=1e-12)
