"""Level 1's general rows kept with a large sparse read-only level 1
(:mod:`humoto_cli.solvers.sparse_rows`): the row values are the dense products to rounding,
what is kept is kept only for read-only arrays, a kept array is never written, and the
one-QP shortcut's answers at N = 64 (DCM) are those of the dense computations it replaces."""

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Status
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import collect
from humoto_cli.solvers import sparse_rows as sr
from humoto_cli.solvers.derived import frozen
from humoto_cli.solvers.tolerances import weights_within


def frozen_copy(a):
    a = np.array(a)
    a.setflags(write=False)
    return a


def random_sparse(rng, m, n, density, zero_rows=(), zero_cols=()):
    M = rng.normal(size=(m, n)) * (rng.random((m, n)) < density)
    M[list(zero_rows)] = 0.0
    M[:, list(zero_cols)] = 0.0
    return M


def close(a, b, scale):
    """Equal to rounding (entrywise, ``scale`` the sums of the terms' magnitudes): the sums
    differ only in the order of their additions."""
    return bool(np.all(np.abs(a - b) <= 1e-14 * scale))


@pytest.mark.parametrize("seed", range(6))
def test_the_row_values_are_the_dense_products_to_rounding(seed):
    rng = np.random.default_rng(seed)
    m, n = 150 + 20 * seed, 100 + 10 * seed
    zero_rows = () if seed == 0 else (0, 7, m - 1)  # (seed 0: no row of zeros)
    M = random_sparse(rng, m, n, 0.05, zero_rows=zero_rows, zero_cols=(3, n - 1))
    S = sr.SparseRows(M)
    x = rng.normal(size=n)
    assert close(S.times(x), M @ x, np.abs(M) @ np.abs(x) + 1.0)
    assert all(S.times(x)[i] == 0.0 for i in zero_rows)
    assert S.times(np.zeros(n)).tolist() == [0.0] * m
    F = np.asfortranarray(M)  # (the non-zeros in row-major order whatever the memory's)
    assert close(sr.SparseRows(F).times(x), M @ x, np.abs(M) @ np.abs(x) + 1.0)
    assert sr.SparseRows(np.zeros((m, n))).times(x).tolist() == [0.0] * m


def test_only_large_sparse_read_only_levels_are_kept():
    rng = np.random.default_rng(1)
    M = random_sparse(rng, 150, 150, 0.04)
    assert sr.general_rows(M) is None  # writeable: its numbers may change
    F = frozen_copy(M)
    kept = sr.general_rows(F)
    assert kept is not None and sr.general_rows(F) is kept  # kept with the array
    assert sr.general_rows(frozen_copy(M[:40])) is None  # small: the dense computations
    dense = frozen_copy(random_sparse(rng, 150, 150, 0.5))
    assert sr.general_rows(dense) is None and sr.general_rows(dense) is None
    zeros = frozen_copy(np.zeros((150, 150)))
    assert sr.general_rows(zeros).sparse.times(np.ones(150)).tolist() == [0.0] * 150
    view = M[:, :]
    view.setflags(write=False)
    assert sr.general_rows(view) is None  # a read-only view of writeable memory


def test_general_rows_are_one_read_only_object_while_keep_repeats():
    rng = np.random.default_rng(2)
    M = frozen_copy(random_sparse(rng, 150, 150, 0.04))
    assert sr.general_rows(M.copy()) is None  # writeable
    general = sr.general_rows(M)
    assert general is sr.general_rows(M)
    keep = np.arange(10, 140)
    C = general.rows(M, keep)
    assert not C.flags.writeable and np.array_equal(C, M[keep])
    assert general.rows(M, keep.copy()) is C  # the same rows by value: the same object
    empty = general.rows(M, np.arange(0))
    assert empty.shape == (0, 150) and not empty.flags.writeable
    other = general.rows(M, np.arange(0, 140, 2))
    assert np.array_equal(other, M[0:140:2])
    keep[:] = 0  # the caller's writeable keep changed afterwards: the kept rows are not fooled
    assert np.array_equal(general.rows(M, np.arange(0, 140, 2)), M[0:140:2])
    assert frozen(C) and not np.shares_memory(C, M)  # (a view would hold M beyond its life)
    scattered = general.rows(M, np.array([5, 3, 4]))
    assert np.array_equal(scattered, M[[5, 3, 4]]) and not scattered.flags.writeable


def test_the_weights_verdict_is_the_dense_one():
    rng = np.random.default_rng(3)
    M = frozen_copy(random_sparse(rng, 150, 150, 0.04))
    general = sr.general_rows(M)
    for w in (np.ones(150), np.r_[np.ones(75), np.full(75, 1e14)]):
        for frozen_w in (w.copy(), frozen_copy(w)):
            for ratio in (1e12, 1e16):
                assert general.weights_within(M, frozen_w, ratio) == weights_within([(M, w)], ratio)
                assert general.weights_within(M, frozen_w, ratio) == weights_within([(M, w)], ratio)


def test_differing_rows_are_the_dense_comparison():
    rng = np.random.default_rng(4)
    C = random_sparse(rng, 120, 140, 0.05)
    old = C.copy()
    old[[3, 50, 119]] += 1.0
    expected = (C != old).any(axis=1)
    assert np.array_equal(sr.differing_rows(C, old), expected)  # writeable: compared afresh
    Cf, oldf = frozen_copy(C), frozen_copy(old)
    first = sr.differing_rows(Cf, oldf)
    assert np.array_equal(first, expected) and sr.differing_rows(Cf, oldf) is first


def test_screening_never_writes_into_a_read_only_rows():
    rng = np.random.default_rng(5)
    C = frozen_copy(random_sparse(rng, 120, 140, 0.05))
    old = frozen_copy(random_sparse(rng, 120, 140, 0.05))
    before = C.tobytes()
    stale = np.zeros(120, dtype=bool)
    stale[[1, 2, 60]] = True
    S = sr.screened_rows(C, old, stale)
    expected = np.array(C)
    expected[stale] = old[stale]
    assert C.tobytes() == before and np.array_equal(S, expected) and not S.flags.writeable
    assert sr.screened_rows(C, old, stale.copy()) is S  # the same pair and rows: the same object
    other = stale.copy()
    other[5] = True
    T = sr.screened_rows(C, old, other)
    assert T is not S and np.array_equal(T[5], old[5]) and C.tobytes() == before
    W = np.array(C)  # a writeable C is the caller's own: written in place
    assert sr.screened_rows(W, old, stale) is W and np.array_equal(W, expected)
    assert sr.screened_rows(C, np.array(old), stale).flags.writeable is False and C.tobytes() == before


@pytest.fixture(scope="module")
def walk64():
    return load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml",
                         ["controller.horizon.N=64", "controller.model.parametrisation=auto"])


def test_the_walk_at_n64_is_the_dense_computations_to_rounding(walk64, monkeypatch):
    """Each step of WPG v.04 at N = 64 (DCM, general rows kept and screened, level 1's
    values from its non-zeros) against the same run with the dense computations (no level
    large enough), twice (the second time from the kept objects)."""
    from humoto_cli.solvers import lexicographic

    seen = []
    real = lexicographic._fast_one_qp

    def spy(hierarchy, *args, **kwargs):
        seen.append((hierarchy.levels[0].stacked[0], hierarchy.levels[1].stacked[0]))
        return real(hierarchy, *args, **kwargs)

    monkeypatch.setattr(lexicographic, "_fast_one_qp", spy)
    sparse, status = collect(walk64)
    again, _ = collect(walk64)
    assert status is Status.OPTIMAL and all(r.solution.status is Status.OPTIMAL for r in sparse + again)
    assert sr.general_rows(seen[5][0]) is not None  # the route under test
    monkeypatch.setattr(sr, "SPARSE_MIN_SIZE", 10**12)
    dense, _ = collect(walk64)
    assert len(sparse) == len(dense) == len(again) > 20
    for a, b, c in zip(sparse, again, dense):
        scale = 1.0 + np.max(np.abs(c.solution.chi))
        assert np.max(np.abs(a.solution.chi - c.solution.chi)) <= 1e-12 * scale
        assert np.max(np.abs(b.solution.chi - c.solution.chi)) <= 1e-12 * scale


def test_a_repeated_run_gives_the_backend_the_same_read_only_rows(walk64, monkeypatch):
    """What the kept-factor backend may rely on: at N = 64 ``qp.C`` is read-only, and a run
    repeated hands it, step by step, the very objects of the first run (the kept rows, or
    the kept screened rows after the same last rows)."""
    from humoto_cli.solvers.backends.kept_factor_backend import KeptFactorBackend

    given = []
    real = KeptFactorBackend.solve

    def spy(self, qp, **kwargs):
        given.append(qp.C)
        return real(self, qp, **kwargs)

    monkeypatch.setattr(KeptFactorBackend, "solve", spy)
    collect(walk64)
    first = len(given)
    collect(walk64)
    assert first > 20 and len(given) == 2 * first
    assert all(not C.flags.writeable for C in given)
    assert all(a is b for a, b in zip(given[:first], given[first:]))


def test_the_kept_rows_go_with_their_level():
    import gc

    M = frozen_copy(random_sparse(np.random.default_rng(6), 150, 150, 0.04))
    general = sr.general_rows(M)
    general.rows(M, np.arange(10, 140))
    before = len(sr._GENERAL)
    del M, general
    gc.collect()
    assert len(sr._GENERAL) == before - 1


def test_daqp_takes_read_only_rows():
    """DAQP's own buffers must be writeable: a kept (read-only) ``qp.C`` is copied for it, and
    the answer is the one for the same rows writeable."""
    from humoto_cli.solvers.backends.daqp_backend import DaqpBackend
    from humoto_cli.solvers.qp import QP

    rng = np.random.default_rng(7)
    n, m = 6, 4
    A = rng.normal(size=(n, n))
    H, g, C = A.T @ A + np.eye(n), rng.normal(size=n), rng.normal(size=(m, n))
    bounds = (-np.ones(m) * 0.1, np.ones(m) * 0.1, -np.ones(n), np.ones(n))
    kept = frozen_copy(C)
    ro = DaqpBackend().solve(QP(H, g, kept, *bounds))
    rw = DaqpBackend().solve(QP(H, g, C.copy(), *bounds))
    assert ro.status is Status.OPTIMAL and np.array_equal(ro.y, rw.y) and kept.tobytes() == C.tobytes()
