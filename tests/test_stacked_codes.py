"""Stacked activation codes: the hot start's active set as one int8 per row of a hierarchy.

Checked against independent truth: the per-task shift of the active sets
(:func:`shift_active_set`, whose semantics tests/test_shifts.py fixes), the per-task codes
(:attr:`Solution.active_codes`), and a solve from the per-task guess."""

import sys
from pathlib import Path

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Activation, Status
from humoto_cli.mpc.affine import FIXED, INTERVAL, STEP, Layout
from humoto_cli.mpc.shift import code_map, shift_active_set
from humoto_cli.solvers import Solver

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from hierarchies import whole_body  # noqa: E402

A, I, L, U = Activation.EQUALITY, Activation.INACTIVE, Activation.LOWER, Activation.UPPER


def test_stacked_codes_move_like_the_active_sets():
    """The hot start's index map over the stacked rows (tasks regrouped into other levels,
    one gone, one new) moves every task's codes as :func:`shift_active_set` moves its rows."""
    old = {"bounds": [L, U, I, L, U, U], "pairs": [L, U, I, L], "fixed": [U, L], "gone": [L]}
    layouts = {"bounds": Layout(INTERVAL, 3), "pairs": Layout(STEP, 2), "fixed": Layout(FIXED, 2), "new": Layout()}
    old_spans = ((("bounds", 1.0, slice(0, 6)), ("pairs", 1.0, slice(6, 10))),
                 (("fixed", 1.0, slice(0, 2)), ("gone", 1.0, slice(2, 3))))
    new_spans = ((("bounds", 1.0, slice(0, 6)), ("new", 1.0, slice(6, 9))), (("pairs", 1.0, slice(0, 2)), ("fixed", 1.0, slice(2, 4))))
    code = {L: -1, U: 1, I: 0}
    stacked = np.array([code[a] for name in ("bounds", "pairs", "fixed", "gone") for a in old[name]] + [0], dtype=np.int8)
    got = stacked[code_map(old_spans, new_spans, layouts)]
    shifted = shift_active_set(old, layouts, {"bounds": 6, "new": 3, "pairs": 2, "fixed": 2})
    expected = [code[a] for name, size in (("bounds", 6), ("new", 3), ("pairs", 2), ("fixed", 2))
                for a in shifted.get(name, [I] * size)]
    assert got.tolist() == expected == [-1, 1, 1, 0, 0, 0, 0, 0, 0, 0, -1, 1, -1]



def test_stacked_codes_are_the_task_codes_in_row_order_and_work_as_a_guess():
    h = whole_body(60, (20, 66), 1)
    s = Solver().solve(h)
    per_task = s.active_codes
    expected = np.concatenate([per_task[name] for lv in h.levels for name, _, _ in lv.spans])
    np.testing.assert_array_equal(s.stacked_codes, expected)
    by_codes = Solver().solve(h, guess=s.chi, active_set_guess=per_task)
    by_stacked = Solver().solve(h, guess=s.chi, active_set_guess=s.stacked_codes)
    assert by_stacked.status == by_codes.status == Status.OPTIMAL and by_stacked.iterations == by_codes.iterations == 0
    np.testing.assert_array_equal(by_stacked.chi, by_codes.chi)


def test_a_stacked_guess_must_cover_every_row():
    h = whole_body(60, (20, 66), 1)
    with pytest.raises(ValueError, match="one integer per row"):
        Solver().solve(h, active_set_guess=np.zeros(3, dtype=np.int8))
