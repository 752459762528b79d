"""The one-QP shortcut's row checks (:mod:`humoto_cli.solvers.lexicographic`): ``holds`` is
the row-by-row test ``|v_i| <= tol (1 + |r_i|)`` it replaces, ``_inequalities`` the general
rows' test and kept rows it replaces, and a pattern's general rows are read-only down to
their memory (kept things are recognised by them)."""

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
