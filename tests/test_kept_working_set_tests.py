"""The working set's KKT tests (:func:`humoto_cli.solvers.backends.kept_working_set.answer`)
against the computations they stand for: a held row's side is its code or 0 (both sides
equal), tested first as the code, so that an equal-sided bound held at either code gives the
same answer; the stationarity test against the tolerance of the scale 0 first has the full
scale's verdict at that boundary too; the violation reported (one maximum over the bounds' and
the rows' gaps) is :meth:`.QP.infeasibility`'s, with no general rows too."""

import math

import numpy as np
import pytest

from humoto_cli.solvers.backends.kept_working_set import WorkingSet, answer, stationary
from humoto_cli.solvers.qp import QP
from humoto_cli.solvers.tolerances import DEFAULT_TOLERANCES
from test_kept_factor import random_qps
from test_kept_factor_checks import full_verdict
from test_kept_working_set import daqps_working_set, inverse_factor


@pytest.mark.parametrize("seed", range(8))
def test_an_equal_sided_bound_held_at_either_code_gives_the_same_answer(seed):
    """``random_qps``' bound 0 has equal sides: on DAQP's working set it is held, and held at
    the other code (its multiplier then of the code's "wrong" sign: its side is 0) the answer
    is the same, DAQP's; a bound whose sides differ held at the wrong code is refused."""
    tol = DEFAULT_TOLERANCES
    for qp in random_qps(seed, steps=3):
        ref, rows, bounds = daqps_working_set(qp)
        Rinv = inverse_factor(qp.H)
        assert qp.lb[0] == qp.ub[0] and bounds[0] != 0
        found = answer(qp, Rinv, WorkingSet.of_codes(rows, bounds), tol)
        flipped = bounds.copy()
        flipped[0] = -flipped[0]
        other = answer(qp, Rinv, WorkingSet.of_codes(rows, flipped), tol)
        assert found is not None and other is not None
        assert np.array_equal(found[0], other[0]) and np.array_equal(found[1], other[1])
        assert np.abs(found[0] - ref.y).max() <= 1e-10 * (1 + np.abs(ref.y).max())
        sided = np.flatnonzero((bounds != 0) & (qp.lb < qp.ub) & (np.abs(ref.multipliers[:qp.n]) > 1e-6))
        for i in sided:  # (a held bound with a clear multiplier, held at its other side: its target moves)
            wrong = bounds.copy()
            wrong[i] = -wrong[i]
            assert answer(qp, Rinv, WorkingSet.of_codes(rows, wrong), tol) is None


@pytest.mark.parametrize("seed", range(4))
def test_the_stationarity_verdict_at_the_scale_0_tolerance_is_the_full_scales(seed):
    """Residuals around ``rounding sqrt(n)`` (the tolerance of the scale 0, one ulp either
    side) with ``H``, ``y`` and ``g`` so small that the full scale's tolerance is within a few
    ulps of it, and with ordinary ones."""
    rng = np.random.default_rng(seed)
    tol = DEFAULT_TOLERANCES
    n = 30
    for size in (1e-300, 1e-17, 1.0):
        B = rng.standard_normal((n + 3, n))
        H, y, g = size * (B.T @ B), size * rng.standard_normal(n), size * rng.standard_normal(n)
        qp = QP(H, g, np.zeros((0, n)), np.zeros(0), np.zeros(0), np.full(n, -np.inf), np.full(n, np.inf))
        Hy = H @ y
        zero = tol.rounding * math.sqrt(n)
        full = tol.rounding * (1.0 + float((np.abs(H) @ np.abs(y) + np.abs(g)).max())) * math.sqrt(n)
        for limit in (zero, full):
            for worst in (np.nextafter(limit, 0.0), limit, np.nextafter(limit, np.inf), 0.5 * limit, 2.0 * limit):
                residual = rng.uniform(-1.0, 1.0, n) * worst
                residual[rng.integers(n)] = worst * rng.choice([-1.0, 1.0])
                assert stationary(qp, y, Hy, residual, tol) == full_verdict(qp, y, residual, tol), (size, worst)


@pytest.mark.parametrize("seed", range(4))
def test_without_general_rows_the_answer_is_daqps_and_its_violation_the_qps(seed):
    """Bounds alone (``C`` of no rows): on DAQP's working set the answer is DAQP's, and the
    violation it reports is :meth:`.QP.infeasibility` at its answer."""
    rng = np.random.default_rng(seed)
    n = 12
    B = rng.standard_normal((n + 3, n))
    lb, ub = np.full(n, -np.inf), np.full(n, np.inf)
    lb[::2], ub[::2] = -0.1, 0.2
    qp = QP(B.T @ B + 0.1 * np.eye(n), 5 * rng.standard_normal(n), np.zeros((0, n)), np.zeros(0), np.zeros(0), lb, ub)
    ref, rows, bounds = daqps_working_set(qp)
    assert bounds.any()
    found = answer(qp, inverse_factor(qp.H), WorkingSet.of_codes(rows, bounds), DEFAULT_TOLERANCES)
    assert found is not None
    assert np.abs(found[0] - ref.y).max() <= 1e-10 * (1 + np.abs(ref.y).max())
    assert found[3] == qp.infeasibility(found[0])
