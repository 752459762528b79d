"""What the solver derives once per compiled structure, and the working set a step hands
the next (issue 13), against independent truth: a fresh computation on writeable copies of
the same numbers, the general path of the solver, and the answer's own row values."""

import gc

import numpy as np
import pytest

from humoto_cli.core.hierarchy import CODE_LOWER, CODE_UPPER, Hierarchy, Level, Status
from humoto_cli.sim.loop import Collect, run
from humoto_cli.solvers import Solver
from humoto_cli.solvers.derived import ByIdentity, frozen
from humoto_cli.solvers.lexicographic import _PATTERNS, _SQUARES, Workspace
from humoto_cli.solvers.tolerances import _WITHIN
from test_solver_shortcuts import two_level
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir


def read_only(a: np.ndarray) -> np.ndarray:
    b = np.array(a)
    b.setflags(write=False)
    return b


def compiled(h: Hierarchy) -> Hierarchy:
    """``h`` with every level's rows and weights in read-only arrays of their own (as a
    compiled structure hands them)."""
    levels = []
    for lv in h.levels:
        M, lo, hi, w = lv.stacked
        levels.append(Level.stacked_rows(read_only(M), lo, hi, read_only(w), lv.spans))
    return Hierarchy.trusted(h.variables, tuple(levels))


def test_frozen_means_read_only_down_to_the_memory():
    a = np.arange(4.0)
    assert not frozen(a)
    a.setflags(write=False)
    assert frozen(a) and frozen(a[1:])
    base = np.arange(4.0)
    view = base[:]
    view.setflags(write=False)
    assert not frozen(view)  # its base can still be written
    assert frozen(np.frombuffer(b"\0" * 16))


def test_kept_values_live_as_long_as_their_arrays_and_only_for_read_only_ones():
    kept = ByIdentity(2)
    a, b = read_only(np.ones(3)), read_only(np.zeros(3))
    made = []
    assert kept.derive((a, b), lambda: made.append(1) or "ab") == "ab"
    assert kept.derive((a, b), lambda: made.append(1) or "again") == "ab" and made == [1]
    assert kept.get((b, a)) is None  # the order of the arrays counts
    writeable = np.ones(3)
    assert kept.derive((writeable,), lambda: "w") == "w" and kept.get((writeable,)) is None
    del b
    gc.collect()
    assert len(kept) == 0  # dropped with its array
    c, d, e = (read_only(np.full(2, k)) for k in range(3))
    for x in (c, d, e):
        kept.derive((x,), lambda: "x")
    assert len(kept) == 2 and kept.get((c,)) is None  # the least recently used one went


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("general_rows", [False, True])
def test_read_only_levels_give_the_answers_of_writeable_copies_and_share_what_they_derive(seed, general_rows):
    """The one-QP path on a compiled hierarchy (read-only rows): the same answer, bit for
    bit, as on writeable copies of the same numbers (recognised by comparing them), and a
    second solver takes level 2's Hessian and level 1's pattern from the arrays' entries
    instead of deriving them again."""
    h = two_level(seed, general_rows=general_rows)
    frozen_h = compiled(h)
    plain = Solver().solve(h)
    first, second = Solver(), Solver()
    a = first.solve(frozen_h)
    b = second.solve(frozen_h)
    assert plain.status == a.status == b.status == Status.OPTIMAL
    np.testing.assert_array_equal(a.chi, plain.chi)
    np.testing.assert_array_equal(b.chi, plain.chi)
    M1, M2, w2 = frozen_h.levels[0].stacked[0], frozen_h.levels[1].stacked[0], frozen_h.levels[1].stacked[3]
    assert _PATTERNS.get((M1,)) is not None
    if not general_rows or plain.objectives[0] < 1e-12:  # (level 1 can hold: the one QP)
        assert len(first.workspace.squares) == 1 and len(second.workspace.squares) == 0
        assert second.workspace.last_squares is first.workspace.last_squares
        t = first.tolerances
        assert _SQUARES.get((M2, w2), (t.singular, t.weight_ratio)) is first.workspace.last_squares
        if general_rows:  # level 1's weight verdict, kept with its rows and weights
            w1 = frozen_h.levels[0].stacked[3]
            assert _WITHIN.get((M1, w1), (t.weight_ratio,)) is True
            assert not a.warnings and not b.warnings


def test_a_steps_working_set_holds_its_rows_at_their_sides_and_hot_starts_the_same_answer():
    """Each walking step's working codes (DAQP's final working set over the hierarchy's
    rows): a row in it lies at that side at the answer (to rounding), it is part of the
    active set within the report tolerance, and as the next guess of the same hierarchy it
    gives the general path's answer."""
    keep = Collect()
    run(load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml"), [keep], max_steps=30)
    checked = 0
    for record in keep.records:
        s, h = record.solution, record.hierarchy
        if s.working_codes is None:
            continue
        checked += 1
        at = 0
        for lv in h.levels:
            M, lo, hi, _ = lv.stacked
            codes = s.working_codes[at:at + lo.size]
            at += lo.size
            r = M @ s.chi
            ineq = lo < hi
            low, up = ineq & (codes == CODE_LOWER), ineq & (codes == CODE_UPPER)
            assert np.all(np.abs(r[low] - lo[low]) <= 1e-12 * (1 + np.abs(lo[low])))
            assert np.all(np.abs(r[up] - hi[up]) <= 1e-12 * (1 + np.abs(hi[up])))
        stacked = s.stacked_codes
        inequality = np.concatenate([lv.stacked[1] < lv.stacked[2] for lv in h.levels])
        inside = inequality & (s.working_codes != 0)
        np.testing.assert_array_equal(s.working_codes[inside], stacked[inside])
        hot = Solver().solve(h, guess=s.chi, active_set_guess=s.working_codes)
        general = Solver()
        general.workspace = Workspace(shortcuts=False)
        cold = general.solve(h)
        assert hot.status == cold.status == Status.OPTIMAL
        np.testing.assert_allclose(hot.chi, cold.chi, atol=1e-9)
    assert checked == len(keep.records)  # every step of the walk came from the one QP


def test_the_least_recently_used_entry_goes_first():
    kept = ByIdentity(2)
    a, b, c = (read_only(np.full(2, v)) for v in (1.0, 2.0, 3.0))
    kept.put((a,), "a")
    kept.put((b,), "b")
    assert kept.get((a,)) == "a"  # a used last
    kept.put((c,), "c")
    assert kept.get((a,)) == "a" and kept.get((b,)) is None and kept.get((c,)) == "c"


def test_a_hessian_recognised_by_identity_is_not_solved_with_another_ones_numbers(monkeypatch):
    """Two Hessians of one fingerprint (a crafted collision) in a slot that keeps one
    workspace: the second refactorises the workspace of the first; the first, recognised
    before by its identity, is then solved with its own numbers again (found by the review of
    issue 13: its workspace was taken as it was)."""
    from humoto_cli.solvers.backends import base, daqp_backend
    from humoto_cli.solvers.qp import QP

    monkeypatch.setattr(daqp_backend, "HESSIANS_PER_SLOT", 1)
    rng = np.random.default_rng(0)
    n = 4
    B = rng.standard_normal((6, n))
    H = B.T @ B + np.eye(n)
    base.fingerprint(H)
    probe = base._PROBES[n * n]
    for a in np.linspace(0.1, 0.5, 4001):  # two diagonal entries changed so that the product stays
        H2 = H.copy()
        H2.flat[0] += a * probe[-1]
        H2.flat[-1] -= a * probe[0]
        if base.fingerprint(H2) == base.fingerprint(H) and not np.array_equal(H2, H) and np.all(np.linalg.eigvalsh(H2) > 0):
            break
    else:
        pytest.skip("no exact collision found for this probe")
    g = rng.standard_normal(n)
    none, lb, ub = np.zeros(0), np.full(n, -10.0), np.full(n, 10.0)
    be = daqp_backend.DaqpBackend()
    qp1 = QP(H, g, np.zeros((0, n)), none, none, lb, ub, kept_H=True)
    qp2 = QP(H2, g, np.zeros((0, n)), none, none, lb, ub, kept_H=True)
    be.solve(qp1, slot=-1)
    be.solve(qp2, slot=-1)
    again = be.solve(qp1, slot=-1)
    assert again.status == Status.OPTIMAL
    np.testing.assert_allclose(again.y, -np.linalg.solve(H, g), rtol=1e-12, atol=1e-12)
