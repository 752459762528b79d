"""The bounds that level 1's simple rows make (:class:`humoto_cli.solvers.lexicographic._BoundsPattern`):
on each column the intersection of its rows' intervals ``lo_i <= g_i x_c <= hi_i``, computed
here row by row."""

import numpy as np
import pytest

from humoto_cli.solvers.lexicographic import _BoundsPattern


def by_rows(M, lo, hi):
    """The bounds from each simple row in turn (sides swapped for a negative gain)."""
    n = M.shape[1]
    lb, ub = np.full(n, -np.inf), np.full(n, np.inf)
    for i, row in enumerate(M):
        cols = np.flatnonzero(row)
        if cols.size != 1:
            continue
        c, g = cols[0], row[cols[0]]
        a, b = (lo[i] / g, hi[i] / g) if g > 0 else (hi[i] / g, lo[i] / g)
        lb[c], ub[c] = max(lb[c], a), min(ub[c], b)
    return lb, ub


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("shape", ["unique", "shared", "permutation"])
def test_the_bounds_are_each_columns_intersection(seed, shape):
    rng = np.random.default_rng(seed)
    n = 12
    if shape == "permutation":
        M = np.eye(n)[rng.permutation(n)]
    else:
        cols = rng.permutation(n)[:8] if shape == "unique" else rng.integers(0, 4, size=8)
        simple = np.zeros((8, n))
        simple[np.arange(8), cols] = rng.choice([-2.5, -1.0, 1.0, 0.5, 3.0], size=8)
        general = rng.normal(size=(5, n))  # (rows of several non-zeros: no bounds)
        M = np.vstack([general[:2], simple, general[2:]])[rng.permutation(13)]
    m = M.shape[0]
    lo = rng.normal(size=m) - 2.0
    hi = lo + rng.random(m) * 4.0
    lo[rng.random(m) < 0.2] = -np.inf
    hi[rng.random(m) < 0.2] = np.inf
    pattern = _BoundsPattern(M)
    lb, ub = pattern.bounds(lo, hi, n)
    elb, eub = by_rows(M, lo, hi)
    assert lb.tolist() == elb.tolist() and ub.tolist() == eub.tolist()  # (the same divisions: the same bits)
