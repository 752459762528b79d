"""Method ``qp`` against a reference that shares no code with it.

The two-level problem is written here directly in cvxpy and solved by Clarabel: for a
feasible hard level 1, level-1 optimality is "every hard row holds", so the reference is

    min  sum_t w_t ||v_t(x)||^2  over level 2's rows      (v: the violation (2.2))
    s.t. lo <= M x <= hi         for level 1's rows,

with ``v = pos(M x - hi) - pos(lo - M x)`` (squares of the positive parts; equality rows
are ordinary least squares).  Nothing of hmt's null-space elimination, feasible set,
level QPs or polish is used.  Level-2 optima need not be unique: the objective values are
compared, and the hard rows checked at hmt's answer.
"""

import warnings

import cvxpy as cp
import numpy as np
import pytest

from humoto_cli.solvers import BACKEND_NAMES, Solver
from test_qp_method import two_level


def reference(h) -> float:
    """Level 2's optimal objective subject to level 1, by cvxpy + Clarabel."""
    x = cp.Variable(h.n)
    hard, soft = h.levels
    M, lo, hi, _ = hard.stacked
    eq = lo == hi
    cons = []
    if eq.any():
        cons.append(M[eq] @ x == lo[eq])
    for side, bound in ((1, hi), (-1, lo)):
        rows = ~eq & np.isfinite(bound)
        if rows.any():
            cons.append(side * (M[rows] @ x) <= side * bound[rows])
    cost = 0
    for e in soft.entries:
        r = e.task.A @ x
        up, dn = np.isfinite(e.task.upper), np.isfinite(e.task.lower)
        if up.any():
            cost += e.weight * cp.sum_squares(cp.pos(r[up] - e.task.upper[up]))
        if dn.any():
            cost += e.weight * cp.sum_squares(cp.pos(e.task.lower[dn] - r[dn]))
    prob = cp.Problem(cp.Minimize(cost), cons)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11, max_iter=500)
    assert prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE), prob.status
    return float(prob.value)


@pytest.mark.parametrize("seed", range(40))
def test_qp_equals_the_direct_formulation(seed):
    h = two_level(seed, feasible=True)
    ref = reference(h)
    for backend in BACKEND_NAMES + ("qpsolvers:highs",):
        s = Solver("qp", backend).solve(h)
        assert s.status.value == "optimal", (backend, s.message)
        assert s.objectives[0] <= 1e-12, backend  # the hard rows hold (squared violations)
        assert s.objectives[1] == pytest.approx(ref, rel=1e-6, abs=1e-8), backend
