"""Hot starts: the previous plan moved by one control period, as every family declares it.

The generic mechanism is checked on values built here; each family's declaration is checked
on real consecutive steps (T_s = T): the guess equals the previous solution with its first
interval dropped per block (the widths written here from the models' definitions), footsteps
dropped only when one was made, and it is closer to the next solution than the unshifted plan
(a wrong width would not be)."""

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Activation
from humoto_cli.families import load_scenario
from humoto_cli.mpc.affine import FIXED, INTERVAL, STEP, Layout, shift_rows
from humoto_cli.mpc.shift import shift_active_set, shift_solution
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import collect

A, I, L, U = Activation.EQUALITY, Activation.INACTIVE, Activation.LOWER, Activation.UPPER


def test_rows_move_as_their_layout_says():
    old = np.arange(1.0, 9.0)  # 4 periods of 2 rows
    assert shift_rows(old, Layout(INTERVAL, 2), 8).tolist() == [3, 4, 5, 6, 7, 8, 0, 0]
    assert shift_rows(old, Layout(INTERVAL, 4), 8).tolist() == [5, 6, 7, 8, 0, 0, 0, 0]
    assert shift_rows(old, Layout(STEP, 2), 8).tolist() == old.tolist()  # no footstep made
    assert shift_rows(old, Layout(STEP, 2), 6).tolist() == [3, 4, 5, 6, 7, 8]  # the first one was made
    assert shift_rows(old, Layout(STEP, 2), 10).tolist() == [1, 2, 3, 4, 5, 6, 7, 8, 0, 0]  # one entered
    assert shift_rows(old, Layout(FIXED, 2), 8).tolist() == old.tolist()
    assert shift_rows(old, Layout(FIXED, 2), 6).tolist() == [0] * 6


def test_solution_blocks_move_by_their_own_layouts():
    old = np.array([1.0, 2, 3, 4, 5, 6, 7, 8, 9, 10])  # cop (3 intervals x 2) then footsteps (2 x 2)
    guess = shift_solution(old, {"cop": 6, "footsteps": 4}, {"cop": 6, "footsteps": 2, "new": 1},
                           {"cop": Layout(INTERVAL, 2), "footsteps": Layout(STEP, 2), "new": Layout()})
    assert guess.tolist() == [3, 4, 5, 6, 0, 0, 9, 10, 0]


def test_active_sets_move_like_the_rows():
    old = {"bounds": [L, U, I, L, U, U], "pairs": [L, U, I, L], "fixed": [U, L], "gone": [L]}
    layouts = {"bounds": Layout(INTERVAL, 3), "pairs": Layout(STEP, 2), "fixed": Layout(FIXED, 2), "new": Layout()}
    shifted = shift_active_set(old, layouts, {"bounds": 6, "pairs": 2, "fixed": 2, "new": 3})
    assert shifted == {"bounds": [L, U, U, I, I, I], "pairs": [I, L], "fixed": [U, L]}


def _consecutive(name, overrides, count=40):
    s = load_scenario(specs_dir() / f"{name}.yaml", overrides)
    records, status = collect(s, count)
    assert status.value == "optimal"
    return zip(records[:-1], records[1:])


def _blocks(chi, variables):
    out, start = {}, 0
    for name, size in variables.items():
        out[name] = chi[start:start + size]
        start += size
    return out


#: rows per interval of each variable block, from the models' definitions of the decision vector
WIDTHS = {"cop": 2, "com_jerk": 2, "wrench": 4, "base_velocity": 2, "body_jerk": 2, "controls": 4, "jerks": 4}


@pytest.mark.parametrize("name, overrides", [
    ("wpg04/walk_forward", []), ("wpg03/leader", []),
    *[("pepper/circle_fast", [f"controller.model.version={v}"]) for v in ("basic", "v1", "v1_sparse", "v3")],
])
def test_each_family_shifts_its_plan_by_one_period(name, overrides):
    moved = closer = 0
    for a, b in _consecutive(name, overrides):
        va, vb = a.program_step.variables, b.program_step.variables
        guess = shift_solution(a.solution.chi, va, vb, b.program_step.layouts)
        old, new, got = _blocks(a.solution.chi, va), _blocks(b.solution.chi, vb), _blocks(guess, vb)
        for block, size in vb.items():
            if block == "footsteps":  # kept, the first dropped when it was made (fewer now), zeros for new ones
                prev = old[block][2:] if size < old[block].size else old[block]
                expected = np.concatenate([prev, np.zeros(size)])[:size]
            else:
                w = WIDTHS[block]
                expected = np.concatenate([old[block][w:], np.zeros(w)])
            assert np.array_equal(got[block], expected), (block, a.step)
            if block != "footsteps":
                w = WIDTHS[block]
                moved += 1
                closer += np.linalg.norm(got[block][:-w] - new[block][:-w]) <= np.linalg.norm(old[block][:-w] - new[block][:-w])
    assert moved and closer / moved > 0.8  # the shifted plan is mostly the better guess of the next one
