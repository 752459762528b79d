"""The hot-start candidate in one KKT solve (humoto_cli/solvers/kkt_start.py) against
independent truth: the closed form of the equality-constrained least squares it stands for
(an SVD null space, numpy's lstsq), the level-by-level candidate, and the general path
(every level by its own QP); and the cases where it must step aside."""

import numpy as np
import pytest

from humoto_cli import Hierarchy, Task
from humoto_cli.core.hierarchy import Status
from humoto_cli.solvers import DEFAULT_TOLERANCES, Solver
from humoto_cli.solvers.hot_start import Candidate, working_rows
from humoto_cli.solvers.kkt_start import Direct, classify, held_signs_hold, signs_hold
from humoto_cli.solvers.lexicographic import Workspace, _all_rows
from humoto_cli.solvers.level_qp import LevelRows, guess_codes


def general(h: Hierarchy):
    s = Solver("lexicographic", "daqp")
    s.workspace = Workspace(shortcuts=False)
    return s.solve(h)


def terminal_like(seed: int, n: int = 24, m_mid: int = 2, m_last: int = 60, lo: float = -0.3, hi: float = 0.3,
                  mid_targets=None) -> Hierarchy:
    """WPG v.04's Hierarchy03 shape: bounds (some end active), a few equality rows (the
    terminal constraint), then least squares with more rows than variables."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((m_mid, n))
    c = rng.standard_normal(m_mid) if mid_targets is None else mid_targets
    B = rng.standard_normal((m_last, n))
    b = 3.0 * rng.standard_normal(m_last)
    half = m_last // 2  # two tasks of other weights
    return Hierarchy.build({"x": n}, [[Task.bounds("box", n, range(n), lo, hi)], [Task.equality("terminal", A, c)],
                                      [(Task.equality("track", B[:half], b[:half]), 1.0),
                                       (Task.equality("smooth", B[half:], b[half:]), 0.05)]])


def candidate(h: Hierarchy, x0, active) -> Candidate:
    return Candidate(_all_rows(h), np.asarray(x0, dtype=float), guess_codes(h, active), DEFAULT_TOLERANCES, {})


def closed_form(h: Hierarchy, fixed: dict[int, float]) -> np.ndarray:
    """``min |B x - b|`` subject to ``A x = c`` and the ``fixed`` variables, by an SVD null
    space of ``A`` over the free variables and lstsq."""
    (M2, c, _, _), (M3, b, _, w3) = h.levels[1].stacked, h.levels[2].stacked
    n = h.n
    x = np.zeros(n)
    cols = np.array(sorted(fixed), dtype=int)
    x[cols] = [fixed[j] for j in cols]
    free = np.setdiff1d(np.arange(n), cols)
    A, B = M2[:, free], M3[:, free] * np.sqrt(w3)[:, None]
    c, b = c - M2 @ x, (b - M3 @ x) * np.sqrt(w3)
    x_p = np.linalg.lstsq(A, c, rcond=None)[0]
    _, s, Vt = np.linalg.svd(A)
    N = Vt[np.sum(s > 1e-12 * s[0]):].T
    z = np.linalg.lstsq(B @ N, b - B @ x_p, rcond=None)[0]
    x[free] = x_p + N @ z
    return x


@pytest.mark.parametrize("seed", range(6))
def test_the_kkt_candidate_is_the_closed_form_and_the_general_path(seed):
    h = terminal_like(seed)
    cold = general(h)
    assert cold.status == Status.OPTIMAL
    active = cold.active_set["box"]
    fixed = {j: (-0.3 if a.value == "lower" else 0.3) for j, a in enumerate(active) if a.value != "inactive"}
    assert fixed, "some bounds are active (else the test shows less)"
    cand = candidate(h, np.zeros(h.n), cold.active_set)
    assert cand.direct is not None  # the one-solve shape
    k, _ = cand.certify()
    assert k == 3 and cand.direct is not None  # certified by the one solve itself
    np.testing.assert_allclose(cand.x, closed_form(h, fixed), atol=1e-10)
    np.testing.assert_allclose(cand.x, cold.chi, atol=1e-9)
    levelwise = candidate(h, np.zeros(h.n), cold.active_set)
    levelwise.direct = None
    levelwise._by_levels()
    assert levelwise.certify()[0] == 3
    np.testing.assert_allclose(cand.x, levelwise.x, atol=1e-12)
    hot = Solver().solve(h, guess=cold.chi, active_set_guess=cold.active_set)
    assert hot.status == Status.OPTIMAL and hot.iterations == 0
    np.testing.assert_allclose(hot.chi, cold.chi, atol=1e-9)


def test_a_last_level_of_too_few_rows_is_solved_level_by_level():
    """Fewer least-squares rows than free variables: the last level does not fix the answer
    (its least-norm step does), the one solve steps aside."""
    h = terminal_like(1, m_last=10, lo=-10.0, hi=10.0)
    cold = general(h)
    cand = candidate(h, np.zeros(h.n), cold.active_set)
    assert cand.direct is None
    hot = Solver().solve(h, guess=cold.chi, active_set_guess=cold.active_set)
    assert hot.status == Status.OPTIMAL
    np.testing.assert_allclose(hot.chi, cold.chi, atol=1e-9)


def test_conflicting_rows_above_the_last_fall_back_to_the_levels():
    """Two equal rows with other targets: they cannot both hold, the KKT matrix is singular;
    the answer is the level-by-level one (the rows' least-squares compromise)."""
    rng = np.random.default_rng(4)
    n = 12
    a = rng.standard_normal(n)
    B = rng.standard_normal((30, n))
    h = Hierarchy.build({"x": n}, [[Task.bounds("box", n, range(n), -10, 10)],
                                   [Task.equality("twice", np.vstack([a, a]), np.array([1.0, 2.0]))],
                                   [Task.equality("track", B, rng.standard_normal(30))]])
    cold = general(h)
    assert cold.status == Status.OPTIMAL
    cand = candidate(h, np.zeros(n), cold.active_set)
    k, _ = cand.certify()
    assert cand.direct is None  # built, not certified, or not built: level by level
    hot = Solver().solve(h, guess=cold.chi, active_set_guess=cold.active_set)
    assert hot.status == Status.OPTIMAL
    np.testing.assert_allclose(a @ hot.chi, 1.5, atol=1e-9)
    np.testing.assert_allclose(hot.chi, cold.chi, atol=1e-8)


def test_a_wrong_guess_is_not_certified_by_the_one_solve():
    """Every bound guessed at its upper side: the one solve's point breaks the bounds' signs
    or rows; the solve goes on and ends at the general path's answer."""
    h = terminal_like(2)
    cold = general(h)
    wrong = {"box": ["upper"] * h.n}
    assert Direct.build(_all_rows(h), np.zeros(h.n), [None] * 3, DEFAULT_TOLERANCES) is None  # nothing held at the last level
    cand = candidate(h, np.zeros(h.n), wrong)
    assert cand.certify()[0] < 3
    hot = Solver().solve(h, guess=cold.chi, active_set_guess=wrong)
    assert hot.status == Status.OPTIMAL
    np.testing.assert_allclose(hot.chi, cold.chi, atol=1e-9)


def test_a_bound_guessed_at_its_other_side_is_final_for_the_one_solve():
    """One active bound guessed at its other side: the one solve's multipliers show it at the
    last level (the answer and its multipliers are unique: the level-by-level certificate
    stops there too), and the solve goes on to the general path's answer."""
    h = terminal_like(3)
    cold = general(h)
    guess = {"box": list(cold.active_set["box"]), "terminal": cold.active_set["terminal"], "track": cold.active_set["track"],
             "smooth": cold.active_set["smooth"]}
    j = next(i for i, a in enumerate(guess["box"]) if a.value != "inactive")
    guess["box"][j] = "upper" if guess["box"][j].value == "lower" else "lower"
    cand = candidate(h, np.zeros(h.n), guess)
    assert cand.direct is not None
    k, _ = cand.certify()
    assert cand.direct is not None and k < 3  # final: not handed to the level-by-level construction
    levelwise = candidate(h, np.zeros(h.n), guess)
    levelwise.direct = None
    levelwise._by_levels()
    assert levelwise.certify()[0] == k
    hot = Solver().solve(h, guess=cold.chi, active_set_guess=guess)
    assert hot.status == Status.OPTIMAL
    np.testing.assert_allclose(hot.chi, cold.chi, atol=1e-9)


def test_matrices_that_repeat_keep_the_level_by_level_factorisations():
    """A time-invariant MPC (the same matrices, new targets): the first solve takes the one KKT
    solve, the next ones the kept factorisations (their re-solve costs less), every answer
    the general path's."""
    solver = Solver()
    previous = None
    for shift in (0.0, 0.01, 0.02, 0.03):
        h = terminal_like(5, mid_targets=np.array([0.2 + shift, -0.1]))
        truth = general(h)
        kw = {} if previous is None else dict(guess=previous.chi, active_set_guess=previous.active_set)
        hot = solver.solve(h, **kw)
        assert hot.status == Status.OPTIMAL
        np.testing.assert_allclose(hot.chi, truth.chi, atol=1e-9)
        previous = hot
    assert any(not isinstance(k, str) for k in solver.workspace.structures)  # a kept Structure


@pytest.mark.parametrize("seed", range(20))
def test_the_sign_test_of_rows_at_their_bounds_is_the_classified_one(seed):
    """held_signs_hold's short form (every row within rounding of its bound) against the
    masks of classify: the same verdict, rows at and off their bounds, right and wrong signs."""
    rng = np.random.default_rng(seed)
    m = 6
    side = rng.choice([-1, 1], m).astype(np.int8)
    b = rng.uniform(-2, 2, m)
    off = rng.random() < 0.5
    r = b + np.where(rng.random(m) < 0.5, 0.0, rng.choice([0.3e-12, 1e-3, -1e-3], m) * off) * (1 + np.abs(b))
    v = np.where(side < 0, np.minimum(r - b, 0.0), np.maximum(r - b, 0.0))
    nu = side * rng.uniform(0, 1, m) * np.where(rng.random(m) < 0.2, -1.0, 1.0)
    tol = DEFAULT_TOLERANCES
    largest = float(np.abs(nu).max())
    _, _, _, inside, wrong_sign = classify(r, v, b, side, tol)
    assert held_signs_hold(r, v, b, side, nu, tol, largest) == signs_hold(nu, wrong_sign, inside, tol, largest)


def test_inequality_rows_above_the_last_held_at_their_bounds():
    """Level 2 of two-sided rows that the tracking level pushes onto their bounds: held there
    by the one solve, their multipliers' signs certified; the answer is the general path's."""
    rng = np.random.default_rng(7)
    n = 16
    A, B = rng.standard_normal((3, n)), rng.standard_normal((40, n))
    b = 4.0 * rng.standard_normal(40)
    free_optimum = np.linalg.lstsq(B, b, rcond=None)[0]
    centre = A @ free_optimum - 2.0 * np.sign(A @ free_optimum)  # the free optimum is outside the rows
    h = Hierarchy.build({"x": n}, [[Task.bounds("box", n, range(n), -50, 50)], [Task("rows", A, centre - 0.5, centre + 0.5)],
                                   [Task.equality("track", B, b)]])
    cold = general(h)
    assert cold.status == Status.OPTIMAL
    assert {a.value for a in cold.active_set["rows"]} & {"lower", "upper"}
    cand = candidate(h, np.zeros(n), cold.active_set)
    assert cand.direct is not None and cand.certify()[0] == 3 and cand.direct is not None
    np.testing.assert_allclose(cand.x, cold.chi, atol=1e-9)


@pytest.mark.parametrize("seed", range(30))
def test_working_rows_are_the_rows_held_by_their_definition(seed):
    """hot_start.working_rows against a row-by-row reading of its definition: equality rows
    (side 0) and inequality rows guessed at a finite bound (that side)."""
    rng = np.random.default_rng(seed)
    m = int(rng.integers(1, 12))
    lo = np.where(rng.random(m) < 0.2, -np.inf, rng.uniform(-1, 0, m))
    hi = np.where(rng.random(m) < 0.2, np.inf, rng.uniform(0, 1, m))
    eq = rng.random(m) < (0.0 if seed % 3 == 0 else 1.0 if seed % 7 == 0 else 0.3)
    lo, hi = np.where(eq, 0.5, lo), np.where(eq, 0.5, hi)
    origins = np.arange(3, 3 + m)
    codes = rng.integers(-1, 3, m + 5).astype(np.int8) if seed % 5 else np.zeros(0, dtype=np.int8)
    rows = LevelRows(np.eye(m), lo, hi, np.ones(m), origins)
    expected = []
    for i in range(m):
        c = codes[origins[i]] if codes.size else 0
        if lo[i] == hi[i]:
            expected.append((i, 0))
        elif c == -1 and np.isfinite(lo[i]):
            expected.append((i, -1))
        elif c == 1 and np.isfinite(hi[i]):
            expected.append((i, 1))
    got = working_rows(rows, codes)
    if not expected:
        assert got is None
    else:
        E, side = got
        assert side.dtype == np.int8
        assert list(zip(E.tolist(), side.tolist())) == expected


def test_the_signed_multipliers_of_last_time_are_tried_first():
    """_SmallestFeasible: a level that asks again with bounds its last answer still holds gets
    that answer first (no QP); with bounds it breaks, the smallest feasible point (DAQP),
    checked against the bounds and against a smaller-norm point found by projection."""
    from humoto_cli.solvers.hot_start import _SmallestFeasible

    rng = np.random.default_rng(2)
    A = rng.standard_normal((6, 4))
    lo, hi = np.full(6, 0.1), np.full(6, 5.0)
    lo[3:], hi[3:] = -np.inf, np.inf
    model = _SmallestFeasible(A)
    first = next(model.solve(lo, hi, 1e-12, level=2))
    assert first is not None and np.all(A @ first >= lo - 1e-9) and np.all(A @ first <= hi + 1e-9)
    again = model.solve(lo, hi, 1e-12, level=2)
    assert next(again) is first  # the last answer, no QP
    other = next(model.solve(lo, hi, 1e-12, level=3))  # another level: its own QP
    np.testing.assert_allclose(other, first, atol=1e-9)
    moved = lo + 1.0
    t = next(model.solve(moved, hi + 1.0, 1e-12, level=2))
    assert t is not first and np.all(A @ t >= moved - 1e-9)
    # the smallest: no feasible point of smaller norm along the segment to the origin
    for s in (0.9, 0.99):
        assert np.any(A @ (s * t) < moved - 1e-9)


def _frozen_rows(levels: list[LevelRows]) -> list[LevelRows]:
    """The levels with read-only copies of their arrays (as a compiled structure hands them)."""
    out = []
    for rows in levels:
        arrays = [np.array(a) for a in (rows.M, rows.lo, rows.hi, rows.w)]
        for a in arrays:
            a.flags.writeable = False
        out.append(LevelRows(*arrays, rows.origins))
    return out


@pytest.mark.parametrize("seed", range(4))
def test_the_kkt_matrix_kept_with_read_only_rows_serves_new_targets(seed):
    """Read-only level matrices (a compiled structure's): the KKT matrix and its inverse are
    kept with them (one entry for the matrices, free columns and rows above), and a
    candidate with new targets from the kept entry is the closed form of those targets,
    bit for bit the candidate made without keeping (writeable copies)."""
    from humoto_cli.solvers.kkt_start import _KKTS

    h = terminal_like(seed, mid_targets=np.array([0.2, -0.1]))
    cold = general(h)
    codes = guess_codes(h, cold.active_set)
    fixed = {j: (-0.3 if a.value == "lower" else 0.3) for j, a in enumerate(cold.active_set["box"]) if a.value != "inactive"}
    levels = _frozen_rows(_all_rows(h))
    before = len(_KKTS)
    first = Candidate(levels, np.zeros(h.n), codes, DEFAULT_TOLERANCES)
    assert first.direct is not None and first.certify()[0] == 3
    kept = len(_KKTS)
    assert kept == min(before + 1, _KKTS.size)  # (a new entry: new arrays)
    # the same matrices, other targets for the terminal rows: the kept entry, no new one
    h2 = terminal_like(seed, mid_targets=np.array([0.21, -0.09]))
    c = _frozen_rows(_all_rows(h2))[1].lo
    moved = [levels[0], LevelRows(levels[1].M, c, c, levels[1].w, levels[1].origins), levels[2]]
    again = Candidate(moved, np.zeros(h.n), codes, DEFAULT_TOLERANCES)
    assert again.direct is not None and len(_KKTS) == kept
    fresh = Candidate([LevelRows(*(np.array(a) for a in (r.M, r.lo, r.hi, r.w)), r.origins) for r in moved],
                      np.zeros(h.n), codes, DEFAULT_TOLERANCES)
    np.testing.assert_array_equal(again.x, fresh.x)
    np.testing.assert_allclose(again.x, closed_form(h2, fixed), atol=1e-10)
    if again.certify()[0] == 3:  # (the bounds guessed for the old targets may not be optimal for the new)
        np.testing.assert_allclose(again.x, general(h2).chi, atol=1e-9)


@pytest.mark.parametrize("seed", range(20))
def test_the_sign_test_with_equality_rows_among_the_held_ones_is_the_classified_one(seed):
    """held_signs_hold's short form over rows at their bounds mixed with equality rows (side
    0, free multipliers of any sign, held or not) against the masks of classify."""
    rng = np.random.default_rng(100 + seed)
    m = 7
    side = rng.choice([-1, 0, 1], m).astype(np.int8)
    b = rng.uniform(-2, 2, m)
    off = rng.random() < 0.5
    r = b + np.where(rng.random(m) < 0.5, 0.0, rng.choice([0.3e-12, 1e-3, -1e-3], m) * off) * (1 + np.abs(b))
    v = np.where(side < 0, np.minimum(r - b, 0.0), np.where(side > 0, np.maximum(r - b, 0.0), r - b))
    nu = np.where(side == 0, rng.uniform(-1, 1, m), side * rng.uniform(0, 1, m)) * np.where(rng.random(m) < 0.2, -1.0, 1.0)
    tol = DEFAULT_TOLERANCES
    largest = float(np.abs(nu).max())
    _, _, _, inside, wrong_sign = classify(r, v, b, side, tol)
    assert held_signs_hold(r, v, b, side, nu, tol, largest) == signs_hold(nu, wrong_sign, inside, tol, largest)
