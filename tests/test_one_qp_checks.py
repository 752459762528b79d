"""The one-QP shortcut's pieces (:mod:`humoto_cli.solvers.lexicographic`): ``holds`` is the
row-by-row test ``|v_i| <= tol (1 + |r_i|)`` it replaces, ``_inequalities`` the general rows'
test and kept rows it replaces, a pattern's general rows are read-only down to their memory
(kept things are recognised by them), and the gradient from a leading block shared by the
levels is the dense one to rounding."""

import numpy as np
import pytest

from humoto_cli.core.task import violation
from humoto_cli.solvers.derived import frozen
from humoto_cli.solvers.lexicographic import Workspace, _bounded, _inequalities, holds


def dense_verdict(r, lo, hi, tol):
    return not np.any(np.abs(violation(r, lo, hi)) > tol * (1.0 + np.abs(r)))


@pytest.mark.parametrize("seed", range(20))
def test_holds_is_the_row_by_row_verdict(seed):
    rng = np.random.default_rng(seed)
    m, tol = int(rng.integers(0, 40)), 1e-9
    lo = rng.normal(size=m)
    hi = lo + np.abs(rng.normal(size=m)) * (rng.random(m) < 0.8)  # (some equalities)
    lo[rng.random(m) < 0.2] = -np.inf
    hi[rng.random(m) < 0.2] = np.inf
    if seed % 5 == 4:  # some rows with lo > hi
        swap = rng.random(m) < 0.3
        lo[swap], hi[swap] = hi[swap] + 1.0, lo[swap]
    scale = 10.0 ** rng.integers(-3, 6, size=m)
    r = np.clip(rng.normal(size=m) * 2.0, np.nan_to_num(lo, neginf=-5.0), np.nan_to_num(hi, posinf=5.0)) * 1.0
    # rows on their sides, just inside or outside by about the tolerance (both of its scales)
    k = rng.integers(0, 4, size=m)
    side = np.where(np.isfinite(hi), hi, np.where(np.isfinite(lo), lo, 0.0)) * scale
    lo_s, hi_s = lo * scale, hi * scale
    r = np.where(k == 0, r * scale, side + rng.choice([-2.0, -0.5, 0.5, 2.0], size=m) * tol * (1.0 + np.abs(side))
                 * (k == 1) + rng.choice([-2.0, -0.5, 0.5, 2.0], size=m) * tol * (k == 2))
    for rr in (r, np.where(rng.random(m) < 0.1, np.nan, r)):
        assert holds(rr, lo_s, hi_s, tol) == dense_verdict(rr, lo_s, hi_s, tol)


def test_holds_on_exact_and_empty_rows():
    assert holds(np.zeros(0), np.zeros(0), np.zeros(0), 1e-9)
    lo, hi = np.array([0.0, -np.inf, 1.0]), np.array([1.0, 2.0, 1.0])
    assert holds(np.array([0.0, 2.0, 1.0]), lo, hi, 0.0)
    assert not holds(np.array([0.0, 2.0 + 1e-6, 1.0]), lo, hi, 1e-9)
    big = np.array([1e9 + 0.5])  # within tol (1 + |r|) but not within tol
    assert holds(big, np.array([-np.inf]), np.array([1e9]), 1e-9) == dense_verdict(big, np.array([-np.inf]), np.array([1e9]), 1e-9)


@pytest.mark.parametrize("seed", range(10))
def test_inequalities_are_the_test_and_kept_rows_they_replace(seed):
    rng = np.random.default_rng(seed)
    m = 30
    rows = np.sort(rng.choice(m, size=int(rng.integers(1, m)), replace=False))
    lo, hi = rng.normal(size=m), rng.normal(size=m) + 2.0
    lo[rng.random(m) < 0.3] = -np.inf
    hi[rng.random(m) < 0.3] = np.inf
    if seed % 3 == 2:
        hi[rows[0]] = lo[rows[0]]  # an equality among the rows
    if seed % 4 == 3:
        lo[rows[-1]] = np.nan
    keep, lk, hk = _inequalities(rows, lo, hi)
    if not (lo[rows] < hi[rows]).all():
        assert keep is None and lk is None and hk is None
        return
    expected = _bounded(rows, lo, hi)
    assert np.array_equal(keep, expected) and np.array_equal(lk, lo[expected]) and np.array_equal(hk, hi[expected])
    if expected is rows:
        assert keep is rows


def test_a_patterns_general_rows_are_read_only_memory_of_their_own():
    M = np.zeros((5, 4))
    M[0, 1] = M[1, 2] = 1.0
    M[2, :2] = M[3, 1:] = 1.0
    M.setflags(write=False)
    pattern = Workspace().bounds_pattern(M)
    assert pattern.general.tolist() == [2, 3] and frozen(pattern.general)


def frozen_copy(a):
    a = np.array(a)
    a.setflags(write=False)
    return a


@pytest.mark.parametrize("seed", range(8))
def test_the_gradient_from_a_shared_leading_block_is_the_dense_one(seed):
    """Levels whose first columns are an earlier one's (a receding horizon's, of several
    shapes) share one leading block, and their gradients are the dense products' to
    rounding; levels that do not (other first columns, too few of them, small) have none."""
    from humoto_cli.solvers.lexicographic import LEAD_MIN_SIZE, _Squares
    from humoto_cli.solvers.tolerances import DEFAULT_TOLERANCES as tol

    rng = np.random.default_rng(seed)
    m, lead_cols = 300, 100
    w = frozen_copy(rng.uniform(0.5, 2.0, size=m))
    common = rng.normal(size=(m, lead_cols)) * (rng.random((m, lead_cols)) < 0.2)
    last, made = None, []
    for width in (8, 8, 10, 10, 10, 12, 8, 12):  # (the first two of one shape: the block made from them)
        tail = rng.normal(size=(m, width)) * (rng.random((m, 1)) < 0.5)
        M = frozen_copy(np.hstack((common, tail)))
        near = last if last is not None and last.M.shape == M.shape else None
        entry = _Squares(M, w, tol, near, last)
        made.append((M, entry))
        last = entry
    leads = [e.lead for _, e in made]
    assert leads[0] is None and all(L is not None for L in leads[1:])
    for M, e in made[1:]:
        L = e.lead
        assert np.shares_memory(L, leads[1]) and np.array_equal(L, M[:, :L.shape[1]])
        assert L.shape[1] >= lead_cols and not L.flags.writeable and not e.tail.flags.writeable
    for M, e in made:
        for _ in range(3):
            x0, b = rng.normal(size=M.shape[1]), rng.normal(size=m)
            r = M @ x0 - b
            dense = M.T @ (e.twice_w * r)
            scale = np.abs(M.T) @ (np.abs(e.twice_w) * (np.abs(M) @ np.abs(x0) + np.abs(b))) + 1.0
            assert np.all(np.abs(e.gradient(M, x0, b) - dense) <= 1e-13 * scale)
    other = frozen_copy(np.hstack((rng.normal(size=(m, lead_cols)), tail)))  # other first columns
    assert _Squares(other, w, tol, None, last).lead is None
    few = frozen_copy(np.hstack((common[:, :20], rng.normal(size=(m, 60)))))  # the block would be under half
    assert _Squares(few, w, tol, None, last).lead is None
    small = frozen_copy(np.hstack((common, tail))[:LEAD_MIN_SIZE // (2 * M.shape[1])])
    assert _Squares(small, w[:small.shape[0]], tol, None, None).lead is None
    if seed == 0:
        x0, b = rng.normal(size=small.shape[1]), rng.normal(size=small.shape[0])
        assert np.array_equal(_Squares(small, w[:small.shape[0]], tol).gradient(small, x0, b),
                              small.T @ (2.0 * w[:small.shape[0]] * (small @ x0 - b)))


def test_the_walk_at_n64_takes_its_gradients_from_one_block_and_its_answers_are_the_dense_ones(monkeypatch):
    """WPG v.04 at N = 64 (DCM): the levels after the first share one leading block, and each
    step's answer is that of the dense gradient to rounding."""
    from humoto_cli.core.hierarchy import Status
    from humoto_cli.families import load_scenario
    from humoto_cli.paths import specs_dir
    from humoto_cli.sim.loop import collect
    from humoto_cli.solvers import lexicographic as lx

    walk = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml",
                         ["controller.horizon.N=64", "controller.model.parametrisation=auto"])
    used = []
    real = lx._Squares.gradient

    def spy(self, M, x0, b):
        used.append(self.lead)
        return real(self, M, x0, b)

    monkeypatch.setattr(lx._Squares, "gradient", spy)
    shared, status = collect(walk)
    assert status is Status.OPTIMAL and len(used) > 20
    leads = [L for L in used if L is not None]
    assert len(leads) >= len(used) - 4 and all(np.shares_memory(L, leads[0]) for L in leads)
    monkeypatch.setattr(lx._Squares, "gradient", lambda self, M, x0, b: M.T @ (self.twice_w * (M @ x0 - b)))
    dense, _ = collect(walk)
    assert len(shared) == len(dense)
    for a, c in zip(shared, dense):
        assert a.solution.status is c.solution.status is Status.OPTIMAL
        assert np.max(np.abs(a.solution.chi - c.solution.chi)) <= 1e-12 * (1.0 + np.max(np.abs(c.solution.chi)))


def test_level1_is_the_pattern_and_the_kept_general_rows():
    """``Workspace.level1``: the pattern of ``bounds_pattern`` and ``general_rows``' object
    for a large sparse read-only level 1 (kept with its pattern), ``None`` for a writeable
    one, a small one, or one without general rows."""
    from humoto_cli.solvers import sparse_rows as sr

    rng = np.random.default_rng(3)
    n = 150
    M = np.zeros((n, n))
    M[np.arange(20), np.arange(20)] = 1.0  # bounds
    M[20:] = rng.normal(size=(n - 20, n)) * (rng.random((n - 20, n)) < 0.04)
    M[20:, 0] = 1.0  # (every general row has a non-zero)
    ws = Workspace()
    F = frozen_copy(M)
    pattern, general = ws.level1(F)
    assert pattern is ws.bounds_pattern(F) and general is sr.general_rows(F) and general is not None
    assert ws.level1(F) == (pattern, general)
    W = M.copy()
    p2, g2 = Workspace().level1(W)
    assert np.array_equal(p2.general, pattern.general) and g2 is None
    bounds = frozen_copy(np.eye(n))
    assert Workspace().level1(bounds)[1] is None
    small = frozen_copy(M[:40, :40])
    assert Workspace().level1(small)[1] is None
