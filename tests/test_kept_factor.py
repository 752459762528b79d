"""DAQP with a kept Cholesky factor (:mod:`humoto_cli.solvers.backends.kept_factor_backend`):
the factor updated from a shared leading block is the factor of the new Hessian (against a
fresh factorisation), the backend's answers are DAQP's on the same QPs (and another solver's),
and WPG v.04 at long horizons, which takes it (``solvers/lexicographic.py``,
``KEPT_FACTOR_N``), solves every step as DAQP on its own does, while the shipped horizons
never take it."""

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Status
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import Collect, run
from humoto_cli.solvers import lexicographic
from humoto_cli.solvers.backends.daqp_backend import DaqpBackend
from humoto_cli.solvers.backends.kept_factor_backend import Factor, KeptFactorBackend
from humoto_cli.solvers.backends.piqp_backend import PiqpBackend
from humoto_cli.solvers.qp import QP


def spd(rng, n):
    B = rng.standard_normal((n + 3, n))
    return B.T @ B + 0.1 * np.eye(n)


def changed_trailing(rng, H, j, n_new=None):
    """A positive definite Hessian of ``n_new`` variables whose leading ``j x j`` block is
    ``H``'s (bit for bit), the rest drawn anew: ``Rᵀ R`` with ``R`` the factor of ``H`` in its
    first ``j`` columns and random columns after them."""
    n_new = H.shape[0] if n_new is None else n_new
    R = np.zeros((n_new, n_new))
    R[:j, :j] = np.linalg.cholesky(H[:j, :j]).T
    R[:, j:] = np.triu(rng.standard_normal((n_new, n_new)))[:, j:]
    R[range(j, n_new), range(j, n_new)] = rng.uniform(1.0, 2.0, n_new - j)
    out = R.T @ R
    out[:j, :j] = H[:j, :j]
    return out


@pytest.mark.parametrize("n, j, n_new", [(12, 9, None), (20, 14, 18), (20, 14, 23), (10, 0, None), (10, 10, 12)])
def test_an_updated_factor_is_the_factor_of_the_new_hessian(n, j, n_new):
    rng = np.random.default_rng(n + j)
    H = spd(rng, n)
    f = Factor(H)
    C = rng.standard_normal((7, n))
    f.rows(C, n)
    for _ in range(3):
        H2 = changed_trailing(rng, H, j, n_new)
        C2 = np.hstack([C[:, :min(j, n)], rng.standard_normal((7, H2.shape[0] - min(j, n)))])
        k = f.update(H2, f.shared(H2, 1))
        assert k >= min(j, H2.shape[0]) or k == H2.shape[0]
        L = np.linalg.cholesky(H2)
        assert np.allclose(f.R, L.T, rtol=0, atol=1e-12 * np.abs(L).max())
        assert np.allclose(f.Rinv @ f.R, np.eye(H2.shape[0]), rtol=0, atol=1e-12)
        assert np.allclose(f.rows(C2, k), C2 @ np.linalg.inv(L.T), rtol=0, atol=1e-11)
        H, C = H2, C2
        n = H.shape[0]


def test_a_hessian_that_is_not_positive_definite_fails():
    H = np.diag([1.0, 2.0, -1.0])
    res = KeptFactorBackend().solve(QP(H, np.ones(3), np.zeros((0, 3)), np.zeros(0), np.zeros(0),
                                       np.full(3, -1.0), np.full(3, 1.0)))
    assert res.status is Status.FAILED and "positive definite" in res.message


def random_qps(seed, steps=8, n=16, m=10):
    """A receding horizon's QPs: the Hessian's trailing columns, the gradient and the rows'
    bounds change at every step, some rows and bounds bind, some bounds are equalities."""
    rng = np.random.default_rng(seed)
    H = spd(rng, n)
    C = rng.standard_normal((m, n))
    out = []
    for _ in range(steps):
        H = changed_trailing(rng, H, n - 4)
        C = np.hstack([C[:, :n - 4], rng.standard_normal((m, 4))])
        lb, ub = np.full(n, -np.inf), np.full(n, np.inf)
        lb[-4:], ub[-4:] = -0.3, 0.2
        lb[0] = ub[0] = 0.05
        u = rng.uniform(0.1, 1.0, m)
        out.append(QP(H, 5 * rng.standard_normal(n), C, -u, u, lb, ub, kept_H=True))
    return out


@pytest.mark.parametrize("seed", range(6))
def test_its_answers_are_daqps_and_piqps(seed):
    kept, daqp, piqp = KeptFactorBackend(), DaqpBackend(), PiqpBackend()
    for qp in random_qps(seed):
        a, b, c = (s.solve(qp, slot=-1) for s in (kept, daqp, piqp))
        assert a.status is b.status is c.status is Status.OPTIMAL
        scale = 1 + np.abs(b.y).max()
        assert np.abs(a.y - b.y).max() <= 1e-10 * scale
        assert np.abs(a.y - c.y).max() <= 1e-6 * scale
        assert qp.infeasibility(a.y) <= 1e-12 * scale


def test_a_repeated_hessian_goes_to_daqp_itself(monkeypatch):
    """The slot's first QP and a Hessian seen before (a repeating gait) are DAQP's own: its
    workspace keeps the factorisation; the answers stay DAQP's."""
    kept, daqp = KeptFactorBackend(), DaqpBackend()
    qps = random_qps(3, steps=4)
    ldp = []
    solve = kept._ldp.solve
    monkeypatch.setattr(kept._ldp, "solve", lambda *a, **kw: ldp.append(1) or solve(*a, **kw))
    for qp in qps + qps:
        a, b = kept.solve(qp, slot=2), daqp.solve(qp, slot=2)
        assert np.abs(a.y - b.y).max() <= 1e-10 * (1 + np.abs(b.y).max())
    assert len(ldp) == len(qps) - 1


def test_hot_start_codes_give_the_same_answer():
    kept, daqp = KeptFactorBackend(), DaqpBackend()
    qps = random_qps(11)
    for qp, nxt in zip(qps, qps[1:]):
        codes = qp.activation(daqp.solve(qp, slot=0).y, 1e-9)
        a, b = kept.solve(nxt, slot=0, active=codes), daqp.solve(nxt, slot=1, active=codes)
        assert np.abs(a.y - b.y).max() <= 1e-10 * (1 + np.abs(b.y).max())


def walk(N, monkeypatch, kept: bool):
    """``wpg04/walk_forward`` at horizon ``N``: the records, how many QPs went to the kept
    factor's backend and how many of them it solved on the least-distance form with an
    updated factor (``kept=False``: the route closed, every QP to DAQP itself)."""
    calls, updates = [], []
    solve, update = KeptFactorBackend.solve, Factor.update

    def counted(self, qp, **kw):
        calls.append(qp.n)
        return solve(self, qp, **kw)

    def updated(self, H, k):
        updates.append(k)
        return update(self, H, k)

    monkeypatch.setattr(KeptFactorBackend, "solve", counted)
    monkeypatch.setattr(Factor, "update", updated)
    monkeypatch.setattr(lexicographic, "KEPT_FACTOR_N", lexicographic.KEPT_FACTOR_N if kept else 10**9)
    s = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml", [f"controller.horizon.N={N}"])
    keep = Collect()
    run(s, [keep])
    return keep.records, len(calls), len(updates)


@pytest.mark.parametrize("N", [40, 64])
def test_long_horizons_take_it_and_solve_as_daqp_does(N, monkeypatch):
    kept, calls, updates = walk(N, monkeypatch, kept=True)
    plain, none, _ = walk(N, monkeypatch, kept=False)
    # the first QP and the Hessians that repeat (N = 40: the gait's patterns) are DAQP's own
    assert calls == len(kept) and none == 0 and 2 * updates >= len(kept) - 1
    assert len(kept) == len(plain)
    for a, b in zip(kept, plain):
        assert a.solution.status is b.solution.status is Status.OPTIMAL
        assert not a.solution.warnings
        step, sol = a.solved
        _, ref = b.solved
        assert np.abs(sol.chi - ref.chi).max() <= 1e-9 * (1 + np.abs(ref.chi).max())


@pytest.mark.parametrize("N", [16, 26])
def test_the_shipped_horizons_never_take_it(N, monkeypatch):
    records, calls, _ = walk(N, monkeypatch, kept=True)
    assert calls == 0 and all(r.solution.status is Status.OPTIMAL for r in records)


def ill_conditioned_pair(monkeypatch):
    """An ill-conditioned QP of the random hierarchies of ``test_qp_method`` (n = 12), a QP
    before it whose Hessian shares its leading 9 x 9 block (the slot's first: the factor then
    kept), and DAQP's own ``solve`` (``DaqpBackend.solve`` is patched by the callers)."""
    from test_qp_method import two_level

    from humoto_cli.solvers import Solver

    seen = []
    solve = DaqpBackend.solve
    monkeypatch.setattr(DaqpBackend, "solve", lambda self, qp, **kw: seen.append(qp) or solve(self, qp, **kw))
    Solver("qp", "daqp").solve(two_level(14, feasible=True))
    qp = next(q for q in seen if q.n == 12)
    first = QP(qp.H.copy(), qp.g, qp.C, qp.l, qp.u, qp.lb, qp.ub)
    first.H[9:, 9:] += np.eye(3)
    return qp, first, solve


def test_an_inexact_least_distance_answer_goes_to_daqp_itself(monkeypatch):
    """An ill-conditioned Hessian (a regularised null space: pivots of 1.7e-5 beside 1.7,
    from the random hierarchies of ``test_qp_method``): DAQP's tolerance on the LDP's rows,
    magnified by ``R⁻¹``, leaves the rows violated by ~1e-6; that answer is replaced by DAQP's
    on the QP itself."""
    qp, first, solve = ill_conditioned_pair(monkeypatch)
    kept = KeptFactorBackend()
    direct, updates = [], []
    update = Factor.update
    monkeypatch.setattr(Factor, "update", lambda self, H, k: updates.append(k) or update(self, H, k))
    monkeypatch.setattr(DaqpBackend, "solve", lambda self, qp, **kw: (self is kept and direct.append(1)) or solve(self, qp, **kw))
    kept.solve(first)
    assert len(direct) == 1
    a, b = kept.solve(qp), DaqpBackend().solve(qp)
    assert updates == [9] and len(direct) == 2  # the LDP's answer, then DAQP's
    assert a.status is Status.OPTIMAL and np.array_equal(a.y, b.y)


_LEXICOGRAPHIC = {}


@pytest.mark.parametrize("seed", range(0, 300, 5))
def test_random_hierarchies_match_the_reference(seed):
    """The property test of every backend (``test_lexicographic_random``) on a sample of its
    hierarchies, one solver for all as there (workspaces reused across problems)."""
    from random_hierarchies import random_hierarchy
    from reference import lexicographic_mismatch
    from reference_cache import reference_b

    from humoto_cli.solvers import Solver

    if not _LEXICOGRAPHIC:
        _LEXICOGRAPHIC.update(kept=Solver("lexicographic", KeptFactorBackend()), daqp=Solver("lexicographic", "daqp"))
    h = random_hierarchy(seed)
    s, d = _LEXICOGRAPHIC["kept"].solve(h), _LEXICOGRAPHIC["daqp"].solve(h)
    assert s.status is Status.OPTIMAL, s.message
    assert lexicographic_mismatch(s.objectives, d.objectives) is None
    ref = reference_b(seed)
    if ref is not None:
        assert lexicographic_mismatch(s.objectives, list(ref)) is None


def test_the_fall_back_to_daqp_gets_what_is_left_of_the_time_limit(monkeypatch):
    """An inexact least-distance answer sends the QP to DAQP itself with what is left of the
    caller's time limit and iteration cap (each DAQP call made to take 30 ms of a 50 ms
    budget), not with the whole of them again (found by the review of issue 13)."""
    import time

    qp, first, solve = ill_conditioned_pair(monkeypatch)
    kept = KeptFactorBackend()
    limits = []

    def slow(self, qp, **kw):
        limits.append((self is kept, kw.get("time_limit"), kw.get("max_iter")))
        time.sleep(0.03)
        return solve(self, qp, **kw)

    monkeypatch.setattr(DaqpBackend, "solve", slow)
    kept.solve(first)
    limits.clear()
    kept.solve(qp, time_limit=0.05, max_iter=20)
    assert [on_qp for on_qp, _, _ in limits] == [False, True]  # the least-distance QP, then DAQP on the QP
    assert limits[1][1] < 0.05 - 0.03 + 1e-3 and limits[1][2] < 20, limits


def test_the_shared_block_is_the_largest_equal_leading_block():
    """:meth:`Factor.shared` against the block found entry by entry: the same Hessian (all of
    it), one changed from column ``j`` on (``j``, after an update that kept ``j`` too), one
    changed inside the kept block at ``i`` (``i``), one of another size (its leading ``j``)."""
    rng = np.random.default_rng(7)
    n, j = 14, 9

    def largest(A, B):
        p = min(A.shape[0], B.shape[0])
        diff = np.nonzero(A[:p, :p] != B[:p, :p])
        return p if not diff[0].size else int(np.maximum(*diff).min())

    H = spd(rng, n)
    f = Factor(H)
    H2 = changed_trailing(rng, H, j)
    assert f.shared(H2, 1) == largest(H2, H) == j
    f.update(H2, j)
    assert f.shared(H2.copy(), 1) == n
    H3 = changed_trailing(rng, H2, j)
    assert f.shared(H3, 1) == largest(H3, H2) == j
    H4 = H2.copy()
    H4[5, 5] += 1.0
    assert f.shared(H4, 1) == largest(H4, H2) == 5
    assert f.shared(H4, 6) == 0
    H5 = changed_trailing(rng, H2, j, n + 3)
    assert f.shared(H5, 1) == largest(H5, H2) == j


def test_a_kept_hessian_is_recognised_by_its_identity_another_by_its_numbers(monkeypatch):
    """A repeated Hessian goes to DAQP itself: a kept one (``QP.kept_H``, never written) when it
    is the same array, another one when its numbers repeat those of another that is not kept;
    the others are solved with the factor updated.  The answers stay DAQP's."""
    kept, daqp = KeptFactorBackend(), DaqpBackend()
    own = []
    solve = DaqpBackend.solve
    monkeypatch.setattr(DaqpBackend, "solve", lambda self, qp, **kw: (own.append(self is kept) or True) and solve(self, qp, **kw))
    qps = random_qps(4, steps=3)
    copies = [QP(qp.H.copy(), qp.g, qp.C, qp.l, qp.u, qp.lb, qp.ub, kept_H=kept_H) for kept_H in (True, False) for qp in qps]
    copies += [QP(qp.H.copy(), qp.g, qp.C, qp.l, qp.u, qp.lb, qp.ub) for qp in qps]
    routes = []
    for qp in qps + qps + copies:
        own.clear()
        a, b = kept.solve(qp, slot=1), daqp.solve(qp, slot=1)
        assert a.status is b.status is Status.OPTIMAL
        assert np.abs(a.y - b.y).max() <= 1e-10 * (1 + np.abs(b.y).max())
        routes.append(bool(own) and own[0])  # DAQP itself on the QP (else the kept factor's LDP or working set)
    assert routes[:3] == [True, False, False]  # the slot's first QP, then new Hessians
    assert routes[3:6] == [True, True, True]  # the same arrays again
    assert routes[6:9] == [False, False, False]  # kept, in new arrays: the factor updated
    assert routes[9:12] == [False, False, False]  # not kept, numbers seen only in kept arrays: the factor updated
    assert routes[12:] == [True, True, True]  # not kept, numbers seen in arrays not kept: DAQP itself
