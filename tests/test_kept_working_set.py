"""A QP's answer on a guessed working set through a kept inverse factor
(:mod:`humoto_cli.solvers.backends.kept_working_set`): on the final working set of DAQP it is
DAQP's answer (and PIQP's), with DAQP's multipliers; on a wrong working set the KKT check
refuses it; and :class:`KeptFactorBackend` takes it when the last step's working set still
holds, its answers DAQP's on the same QPs."""

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Status
from humoto_cli.solvers.backends.daqp_backend import DaqpBackend
from humoto_cli.solvers.backends.kept_factor_backend import KeptFactorBackend
from humoto_cli.solvers.backends.kept_working_set import WorkingSet, answer, codes_of
from humoto_cli.solvers.backends.piqp_backend import PiqpBackend
from humoto_cli.solvers.qp import QP
from humoto_cli.solvers.tolerances import DEFAULT_TOLERANCES
from test_kept_factor import changed_trailing, random_qps, spd


def working_set_answer(qp, Rinv, row_codes, bound_codes, tol):
    """``(y, multipliers)`` of :func:`answer` on the working set of the activation codes
    ``row_codes`` (general rows) and ``bound_codes`` (bounds); ``None`` unless it certifies."""
    found = answer(qp, Rinv, WorkingSet.of_codes(row_codes, bound_codes), tol)
    return None if found is None else found[:2]


def inverse_factor(H):
    return np.linalg.inv(np.linalg.cholesky(H).T)


def daqps_working_set(qp):
    res = DaqpBackend().solve(qp)
    assert res.status is Status.OPTIMAL
    codes = codes_of(res.multipliers)
    return res, codes[qp.n:], codes[:qp.n]


@pytest.mark.parametrize("seed", range(8))
def test_on_daqps_working_set_it_is_daqps_and_piqps_answer(seed):
    for qp in random_qps(seed, steps=3):
        ref, rows, bounds = daqps_working_set(qp)
        found = working_set_answer(qp, inverse_factor(qp.H), rows, bounds, DEFAULT_TOLERANCES)
        assert found is not None
        y, lam = found
        scale = 1 + np.abs(ref.y).max()
        assert np.abs(y - ref.y).max() <= 1e-10 * scale
        assert np.abs(y - PiqpBackend().solve(qp).y).max() <= 1e-6 * scale
        assert np.abs(lam - ref.multipliers).max() <= 1e-8 * (1 + np.abs(ref.multipliers).max())
        # the KKT conditions, checked here independently: H y + g + [I; C]ᵀ lam = 0 (lam < 0 at a lower side)
        assert np.abs(qp.H @ y + qp.g + lam[:qp.n] + qp.C.T @ lam[qp.n:]).max() <= 1e-9 * scale


@pytest.mark.parametrize("seed", range(8))
def test_a_wrong_working_set_is_refused(seed):
    """A row of DAQP's working set dropped (its multiplier was not zero: the answer without
    it crosses the row or moves off the optimum), or a row that is not in it held at a side."""
    rng = np.random.default_rng(seed)
    for qp in random_qps(seed, steps=3):
        ref, rows, bounds = daqps_working_set(qp)
        Rinv = inverse_factor(qp.H)
        held = np.flatnonzero(rows)
        free = np.flatnonzero((rows == 0) & (qp.l < qp.u))
        if held.size:
            dropped = rows.copy()
            dropped[rng.choice(held)] = 0
            assert working_set_answer(qp, Rinv, dropped, bounds, DEFAULT_TOLERANCES) is None
        if free.size:
            added = rows.copy()
            added[rng.choice(free)] = rng.choice([-1, 1])
            out = working_set_answer(qp, Rinv, added, bounds, DEFAULT_TOLERANCES)
            assert out is None
        assert working_set_answer(qp, Rinv, np.zeros_like(rows), np.zeros_like(bounds), DEFAULT_TOLERANCES) is None \
            or not (rows.any() or bounds.any())


def test_dependent_working_rows_give_the_optimum_or_nothing():
    rng = np.random.default_rng(5)
    n = 8
    H = spd(rng, n)
    c = rng.standard_normal(n)
    C = np.vstack([c, c, rng.standard_normal(n)])  # a row twice
    qp = QP(H, 10 * c + rng.standard_normal(n), C, np.full(3, -0.1), np.full(3, 0.1),
            np.full(n, -np.inf), np.full(n, np.inf))
    ref = DaqpBackend().solve(qp)
    codes = np.array([-1, -1, 0], dtype=np.int8)  # both copies held at their lower side
    out = working_set_answer(qp, inverse_factor(H), codes, np.zeros(n, dtype=np.int8), DEFAULT_TOLERANCES)
    assert out is None or np.abs(out[0] - ref.y).max() <= 1e-9 * (1 + np.abs(ref.y).max())


def receding(seed, steps=6, n=16, m=10):
    """QPs whose Hessian's trailing columns change a little at every step (the gradient and
    the rows stay): the final working set of one step is that of the next."""
    rng = np.random.default_rng(seed)
    H = spd(rng, n)
    C = rng.standard_normal((m, n))
    g = 5 * rng.standard_normal(n)
    lb, ub = np.full(n, -np.inf), np.full(n, np.inf)
    lb[-4:], ub[-4:] = -0.3, 0.2
    u = rng.uniform(0.1, 1.0, m)
    out = []
    for _ in range(steps):
        H2 = changed_trailing(rng, H, n - 4)
        H = H + 1e-3 * (H2 - H)
        out.append(QP(H, g, C, -u, u, lb, ub, kept_H=True))
    return out


@pytest.mark.parametrize("seed", range(4))
def test_the_backend_takes_the_last_working_set_when_it_holds(seed, monkeypatch):
    kept = KeptFactorBackend()
    ldp = []
    solve = kept._ldp.solve
    monkeypatch.setattr(kept._ldp, "solve", lambda *a, **kw: ldp.append(1) or solve(*a, **kw))
    qps = receding(seed)
    for qp in qps:
        a, b = kept.solve(qp, slot=-1), DaqpBackend().solve(qp)
        assert a.status is b.status is Status.OPTIMAL
        assert np.abs(a.y - b.y).max() <= 1e-10 * (1 + np.abs(b.y).max())
        assert qp.infeasibility(a.y) <= 1e-12 * (1 + np.abs(a.y).max())
    assert len(ldp) == 1  # the first QP is DAQP's own, the second the LDP's, the others the working set's


@pytest.mark.parametrize("seed", range(4))
def test_the_final_working_set_is_that_of_the_multipliers_signs(seed):
    """:func:`answer`'s final working set is the one its multipliers' signs code
    (:func:`codes_of`, as the least-distance answer's is read), and on it, decoded once, the
    next QP of the receding horizon has DAQP's answer."""
    qps = receding(seed)
    for qp, nxt in zip(qps, qps[1:]):
        ref, rows, bounds = daqps_working_set(qp)
        y, lam, final, _ = answer(qp, inverse_factor(qp.H), WorkingSet.of_codes(rows, bounds), DEFAULT_TOLERANCES)
        expected = WorkingSet.of_codes(codes_of(lam[qp.n:]), codes_of(lam[:qp.n]))
        for name in ("bounds", "bound_codes", "rows", "row_codes"):
            assert np.array_equal(getattr(final, name), getattr(expected, name))
        assert (final.n, final.m) == (qp.n, qp.m)
        again = answer(nxt, inverse_factor(nxt.H), final, DEFAULT_TOLERANCES)
        if again is not None:
            b = DaqpBackend().solve(nxt)
            assert np.abs(again[0] - b.y).max() <= 1e-10 * (1 + np.abs(b.y).max())


@pytest.mark.parametrize("seed", range(4))
def test_the_answers_violation_it_reports_is_the_one_at_its_answer(seed, monkeypatch):
    """The kept factor reports the largest violation of a row or a bound it measured at its
    answer (the caller's feasibility test reads it instead of measuring again): on both its
    routes, the working set's KKT solve and the least-distance form, it is the one measured
    directly at the answer returned (a QP it hands to DAQP itself reports none)."""
    from humoto_cli.solvers.backends import kept_factor_backend

    taken = []
    real = kept_factor_backend.answer

    def spy(*args):
        found = real(*args)
        taken.append(found is not None)
        return found

    monkeypatch.setattr(kept_factor_backend, "answer", spy)
    kept, routes = KeptFactorBackend(), set()
    for qp in random_qps(seed, steps=4) + receding(seed):
        taken.clear()
        res = kept.solve(qp, slot=-1)
        assert res.status is Status.OPTIMAL
        if res.infeasibility is None:
            continue
        r = qp.C @ res.y
        direct = max(0.0, float(np.max(np.concatenate([qp.l - r, r - qp.u, qp.lb - res.y, res.y - qp.ub]))))
        assert res.infeasibility == direct
        routes.add(any(taken))
    assert routes == {True, False}  # (the working set's, the least-distance form's)


@pytest.mark.parametrize("seed", range(4))
def test_a_factor_of_another_hessian_is_refused(seed):
    """The answer through ``R⁻¹`` of a Hessian 1e-10 (relative) away from ``qp.H`` is the
    optimum of another QP: its stationarity residual on ``qp`` is above the rounding level
    that an optimum is certified at (:func:`.polish.polish`: ``Tolerances.rounding (1 +
    max(|H| |y| + |g|)) sqrt(n)``), so the working-set route must refuse it (the LDP and
    DAQP decide) rather than report it optimal."""
    rng = np.random.default_rng(100 + seed)
    for qp in random_qps(seed, steps=3):
        _, rows, bounds = daqps_working_set(qp)
        E = rng.standard_normal(qp.H.shape)
        Hp = qp.H + 1e-10 * np.abs(qp.H).max() * (E + E.T) / 2
        out = working_set_answer(qp, inverse_factor(Hp), rows, bounds, DEFAULT_TOLERANCES)
        if out is None:
            continue
        y, lam = out
        residual = np.abs(qp.H @ y + qp.g + lam[:qp.n] + qp.C.T @ lam[qp.n:]).max()
        scale = 1 + (np.abs(qp.H) @ np.abs(y) + np.abs(qp.g)).max()
        assert residual <= DEFAULT_TOLERANCES.rounding * scale * np.sqrt(qp.n)


def test_a_factor_that_is_not_finite_is_refused():
    """NaN or an overflow in ``R⁻¹`` (``np.linalg.cholesky`` of a matrix with a NaN returns
    NaN, it does not raise) makes ``y`` not finite; a NaN fails no test of the form "residual
    > tolerance", so it must be refused before them, not reported optimal."""
    qp = random_qps(0, steps=1)[0]
    _, rows, bounds = daqps_working_set(qp)
    Rinv = inverse_factor(qp.H)
    for value in (np.nan, 1e308):
        bad = Rinv.copy()
        bad[0, 0] = value
        with np.errstate(all="ignore"):
            assert working_set_answer(qp, bad, rows, bounds, DEFAULT_TOLERANCES) is None
