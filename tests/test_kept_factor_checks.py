"""The kept factor's checks and hints (:mod:`humoto_cli.solvers.backends.kept_working_set`,
:mod:`humoto_cli.solvers.backends.kept_factor_backend`) against the computations they stand
for: the stationarity verdict from the lower scale ``max(|H y| + |g|)`` is the verdict of
the full scale ``max(|H| |y| + |g|)``, at its boundary too; the block a
:class:`.qp.SharedBlock` names is the one comparing the numbers finds; a wrong hint never
gives an answer that is not DAQP's on the QP."""

import math

import numpy as np
import pytest

from humoto_cli.solvers.backends.kept_working_set import stationary
from humoto_cli.solvers.qp import QP
from humoto_cli.solvers.tolerances import DEFAULT_TOLERANCES


def full_verdict(qp, y, residual, tol):
    """The stationarity test as written in full: refused when ``max |residual|`` exceeds
    ``rounding (1 + max(|H| |y| + |g|)) sqrt(n)``."""
    scale = float((np.abs(qp.H) @ np.abs(y) + np.abs(qp.g)).max())
    return not (np.abs(residual).max() > tol.rounding * (1.0 + scale) * np.sqrt(max(qp.n, 1)))


@pytest.mark.parametrize("seed", range(6))
def test_the_stationarity_verdict_is_the_full_scales(seed):
    """Residuals around the full scale's tolerance (and exactly at it, one ulp either side):
    with ``H`` of mixed signs (``|H y|`` well below ``|H| |y|``, the lower scale's test then
    inconclusive) and of one sign (the two scales equal to rounding)."""
    rng = np.random.default_rng(seed)
    tol = DEFAULT_TOLERANCES
    n = 30
    for signs in ("mixed", "positive"):
        B = rng.standard_normal((n + 3, n))
        H = B.T @ B if signs == "mixed" else np.abs(B.T @ B)
        y, g = rng.standard_normal(n), rng.standard_normal(n)
        if signs == "positive":
            y, g = np.abs(y), np.abs(g)
        qp = QP(H, g, np.zeros((0, n)), np.zeros(0), np.zeros(0), np.full(n, -np.inf), np.full(n, np.inf))
        Hy = H @ y
        limit = tol.rounding * (1.0 + float((np.abs(H) @ np.abs(y) + np.abs(g)).max())) * math.sqrt(n)
        for worst in [limit * f for f in (0.01, 0.5, 0.9, 0.999, 1.001, 1.1, 2.0, 100.0)] \
                + [limit, np.nextafter(limit, 0.0), np.nextafter(limit, np.inf)]:
            residual = rng.uniform(-1.0, 1.0, n) * worst
            residual[rng.integers(n)] = worst * rng.choice([-1.0, 1.0])
            assert stationary(qp, y, Hy, residual, tol) == full_verdict(qp, y, residual, tol), (signs, worst / limit)


def squares_sequence(seed, steps=6, rows=40, n=20, tail=4):
    """Least-squares levels of a receding horizon as :class:`.lexicographic._Squares` makes
    them: each from the last (``near``), rows ``M`` whose trailing ``tail`` columns (and, at
    some steps, one leading column) change; the last entry made without ``near``."""
    from humoto_cli.solvers.lexicographic import _Squares

    rng = np.random.default_rng(seed)
    w = rng.uniform(0.5, 2.0, rows)
    M = rng.standard_normal((rows, n)) * (rng.random((rows, n)) < 0.4)
    M[:n, :n] += np.eye(n)
    out = [_Squares(M, w, DEFAULT_TOLERANCES)]
    for step in range(steps):
        M = M.copy()
        M[:, n - tail:] = rng.standard_normal((rows, tail)) * (rng.random((rows, tail)) < 0.5)
        if step % 3 == 2:  # a change inside the leading block as well
            M[rng.integers(rows), rng.integers(n - tail)] += 0.5
        out.append(_Squares(M, w, DEFAULT_TOLERANCES, out[-1]))
    return out


def largest(A, B):
    """The largest leading block in which ``A`` and ``B`` are equal, entry by entry."""
    diff = np.nonzero(A != B)
    return A.shape[0] if not diff[0].size else int(np.maximum(*diff).min())


@pytest.mark.parametrize("seed", range(8))
def test_the_shared_block_of_a_hint_is_the_compared_one(seed):
    """A :class:`.qp.SharedBlock` of :class:`.lexicographic._Squares` names a block that is
    equal (entry by entry) and, the changed columns' numbers being new, the largest one;
    :meth:`Factor.shared` with it gives the block that comparing finds, for any ``least``."""
    from humoto_cli.solvers.backends.kept_factor_backend import Factor

    def kept(H):  # (the backend's view of a kept Hessian: read-only, so the factor keeps it, not a copy)
        view = H.view()
        view.flags.writeable = False
        return view

    seq = squares_sequence(seed)
    assert seq[0].shares is None
    f = Factor(kept(seq[0].H))
    for last, sq in zip(seq, seq[1:]):
        hint = sq.shares
        assert hint is not None and hint.block(last.H) is not None and hint.block(sq.H) is None
        k = hint.block(last.H)
        assert k == largest(sq.H, last.H)
        for least in (1, k, k + 1):
            plain = Factor.shared(f, sq.H, least)
            assert f.shared(sq.H, least, hint) == plain
        f.update(kept(sq.H), f.shared(sq.H, 1, hint))
        assert f.on_hint == (k > 0)  # (a block of none: factorised anew)
        assert np.allclose(f.Rinv @ np.linalg.cholesky(sq.H).T, np.eye(sq.H.shape[0]), rtol=0, atol=1e-10)


def test_a_hint_names_its_hessian_by_identity_and_dies_with_it():
    """A hint for another array (even with the same numbers), or whose Hessian is gone,
    names no block: the factor compares the numbers."""
    import gc

    from humoto_cli.solvers.qp import SharedBlock

    seq = squares_sequence(3, steps=1)
    hint = seq[1].shares
    earlier = seq[0].H
    assert hint.block(earlier) == hint.k and hint.block(earlier.view()) == hint.k
    assert hint.block(earlier.copy()) is None and hint.block(earlier[1:, 1:]) is None
    lone = SharedBlock(earlier.copy(), 5)
    gc.collect()
    assert lone.block(earlier) is None


def wrong_hint_qps(seed, small, n=16, j=10, wrong=14):
    """A receding horizon's QPs, each Hessian a new kept array changed from column ``j`` on
    (the DCM parametrisation's footsteps; by ``small`` of a random change), each carrying a
    hint that claims its first ``wrong > j`` columns are the last one's: every factor update
    taken on it is wrong (a little: a factor of another positive definite Hessian; a lot: no
    factor, an indefinite Schur complement)."""
    from humoto_cli.solvers.qp import SharedBlock
    from test_kept_factor import changed_trailing, spd

    rng = np.random.default_rng(seed)
    H = spd(rng, n)
    C = rng.standard_normal((8, n))
    out, last = [], None
    for _ in range(6):
        H = H + small * (changed_trailing(rng, H, j) - H)  # (H[:j, :j] the same bits)
        lb, ub = np.full(n, -np.inf), np.full(n, np.inf)
        lb[-4:], ub[-4:] = -0.3, 0.2
        u = rng.uniform(0.1, 1.0, 8)
        out.append(QP(H, 5 * rng.standard_normal(n), C, -u, u, lb, ub, kept_H=True,
                      shares=None if last is None else SharedBlock(last, wrong)))
        last = H
    return out


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("small", [1e-3, 1.0])
def test_a_wrong_hint_is_never_taken_silently(seed, small, monkeypatch):
    """With every hint wrong (a block claimed equal that is not), the kept factor's answers
    stay DAQP's on each QP: the working set's answer is certified on the QP itself (its KKT
    conditions with its own ``H``), and the least-distance answer of a factor taken on a hint
    is checked for stationarity on the QP itself, refused, and DAQP on the QP decides (the
    factor dropped)."""
    from humoto_cli.core.hierarchy import Status
    from humoto_cli.solvers.backends.daqp_backend import DaqpBackend
    from humoto_cli.solvers.backends.kept_factor_backend import KeptFactorBackend

    kept = KeptFactorBackend()
    own = []
    solve = DaqpBackend.solve

    def counted(self, qp, **kw):
        own.append(self is kept)
        return solve(self, qp, **kw)

    monkeypatch.setattr(DaqpBackend, "solve", counted)
    for qp in wrong_hint_qps(seed, small):
        a, b = kept.solve(qp, slot=-1), DaqpBackend().solve(qp)
        assert a.status is b.status is Status.OPTIMAL
        assert np.abs(a.y - b.y).max() <= 1e-10 * (1 + np.abs(b.y).max())
    assert sum(own) >= 2  # the slot's first QP, and at least one refused on its hint


def test_a_wrong_hint_that_breaks_the_update_goes_to_daqp_itself():
    """A hint that makes the Schur complement of the claimed block indefinite: not a failure
    of the QP (its Hessian is positive definite) but DAQP's answer on it."""
    from humoto_cli.core.hierarchy import Status
    from humoto_cli.solvers.backends.daqp_backend import DaqpBackend
    from humoto_cli.solvers.backends.kept_factor_backend import KeptFactorBackend
    from humoto_cli.solvers.qp import SharedBlock

    n = 6
    H0 = np.eye(n)
    H1 = np.eye(n)
    H1[0, 0] = 100.0  # inside the claimed block: the kept factor's H₁₁ is 1 there
    H1[0, 5] = H1[5, 0] = 5.0  # with H₁₁ = 1 at (0, 0): H₂₂ - H₁₂ᵀ H₁₁⁻¹ H₁₂ = 1 - 25 < 0
    free = np.full(n, -np.inf), np.full(n, np.inf)
    first = QP(H0, np.ones(n), np.zeros((0, n)), np.zeros(0), np.zeros(0), *free, kept_H=True)
    qp = QP(H1, np.ones(n), np.zeros((0, n)), np.zeros(0), np.zeros(0), *free, kept_H=True, shares=SharedBlock(H0, 4))
    assert np.all(np.linalg.eigvalsh(H1) > 0)
    kept = KeptFactorBackend()
    kept.solve(first)
    a, b = kept.solve(qp), DaqpBackend().solve(qp)
    assert a.status is b.status is Status.OPTIMAL
    assert np.abs(a.y - b.y).max() <= 1e-12


def test_the_long_walks_hints_name_the_compared_blocks(monkeypatch):
    """``wpg04/walk_forward`` at N = 64 (the DCM parametrisation, whose Hessian changes in
    its footsteps' columns): most factor updates take their block on a hint, and each such
    block is the one comparing the numbers finds."""
    from humoto_cli.families import load_scenario
    from humoto_cli.paths import specs_dir
    from humoto_cli.sim.loop import run
    from humoto_cli.solvers.backends.kept_factor_backend import Factor

    shared = Factor.shared
    taken, updates = [], []

    def checked(self, H, least, hint=None):
        k = shared(self, H, least, hint)
        if hint is not None and hint.block(self.H) is not None:
            taken.append(k == shared(self, H, least))
        return k

    update = Factor.update
    monkeypatch.setattr(Factor, "shared", checked)
    monkeypatch.setattr(Factor, "update", lambda self, H, k: updates.append(k) or update(self, H, k))
    run(load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml", ["controller.horizon.N=64"]), [])
    assert all(taken) and len(updates) > 0 and len(taken) >= 0.8 * len(updates)  # (22 of 25: the others change size)


@pytest.mark.parametrize("m, smallest", [(1, 1.0), (5, 1e-3), (16, 1e-9), (16, 1e-160)])
def test_the_bordered_factorisation_is_the_factor_and_its_inverse(m, smallest):
    """:func:`_factor_and_inverse` against ``np.linalg.cholesky`` and ``np.linalg.inv``: ``L``
    with ``L Lᵀ = S`` and ``-L⁻ᵀ`` (upper triangular, exact zeros below the diagonal), to
    rounding; with ``λ_min(S)`` below ``1 / c`` (the bordered matrix does not factorise)
    from the factorisation and inversion apart; an indefinite ``S`` raises."""
    from humoto_cli.solvers.backends.kept_factor_backend import _bordered, _factor_and_inverse

    rng = np.random.default_rng(m)
    Q, _ = np.linalg.qr(rng.standard_normal((m, m)))
    if smallest < 1e-15:  # (a rotation would lose the smallest eigenvalue to rounding: a permutation)
        Q = np.eye(m)[rng.permutation(m)]
    S = Q @ np.diag(np.geomspace(1.0, smallest, m)) @ Q.T
    bordered = _bordered(m)
    bordered[:m, :m] = S
    L, minus_inverse = _factor_and_inverse(bordered, m)
    ref = np.linalg.cholesky(S)
    assert np.abs(L - ref).max() <= 1e-12 * np.abs(ref).max() / max(smallest, 1e-4)
    assert np.array_equal(np.tril(minus_inverse, -1), np.zeros((m, m)))
    assert np.abs(-minus_inverse @ L.T - np.eye(m)).max() <= 1e-13
    S[0, 0] = -1.0
    bordered[:m, :m] = S
    with pytest.raises(np.linalg.LinAlgError):
        _factor_and_inverse(bordered, m)


def test_a_working_set_resized_keeps_the_leading_bounds_and_aligns_the_trailing_ones():
    """:meth:`WorkingSet.resized` against the mapping written out: the leading ``k``
    variables' bounds as they are; the trailing ones' aligned at the end when the variables
    are fewer (the first ones left), as they are when more (new ones at the back); the
    general rows untouched."""
    from humoto_cli.solvers.backends.kept_working_set import WorkingSet

    n, k = 12, 7
    bound_codes = np.zeros(n, dtype=np.int8)
    bound_codes[[1, 6, 7, 8, 10, 11]] = [1, -1, 1, -1, 1, 2]
    row_codes = np.array([0, -1, 0, 1], dtype=np.int8)
    ws = WorkingSet.of_codes(row_codes, bound_codes)
    for n_new in (9, 10, 12, 14):
        out = ws.resized(n_new, k)
        expected = np.zeros(n_new, dtype=np.int8)
        for i, code in enumerate(bound_codes):
            j = i if i < k or n_new >= n else i - (n - n_new)
            if code and (i < k or j >= k):
                expected[j] = code
        ref = WorkingSet.of_codes(row_codes, expected)
        assert (out.n, out.m, out.equalities) == (n_new, 4, True)
        for name in ("bounds", "bound_codes", "rows", "row_codes"):
            assert np.array_equal(getattr(out, name), getattr(ref, name)), (n_new, name)


def test_the_long_walk_keeps_its_working_set_across_its_footsteps_leaving(monkeypatch):
    """``wpg04/walk_forward`` at N = 64: when a footstep leaves the horizon (fewer
    variables), the last working set's bounds of the footsteps left are the next QP's
    (aligned at the end: :meth:`.WorkingSet.resized`), so that after the slot's first QPs
    every QP is solved on it and none on the least-distance form."""
    from humoto_cli.families import load_scenario
    from humoto_cli.paths import specs_dir
    from humoto_cli.sim.loop import run
    from humoto_cli.solvers.backends.daqp_backend import DaqpBackend
    from humoto_cli.solvers.backends.kept_factor_backend import KeptFactorBackend, _identity

    sizes, ldp = [], []
    solve, daqp = KeptFactorBackend.solve, DaqpBackend.solve

    def on_daqp(self, qp, **kw):
        if qp.H is _identity(qp.n):  # (the least-distance form's QP)
            ldp.append(len(sizes))
        return daqp(self, qp, **kw)

    monkeypatch.setattr(KeptFactorBackend, "solve", lambda self, qp, **kw: sizes.append(qp.n) or solve(self, qp, **kw))
    monkeypatch.setattr(DaqpBackend, "solve", on_daqp)
    run(load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml", ["controller.horizon.N=64"]), [])
    assert len(set(sizes)) >= 3  # (the footsteps in the horizon change in number)
    assert ldp == [2], ldp  # (the slot's first QP is DAQP's own, the second has no working set yet)
