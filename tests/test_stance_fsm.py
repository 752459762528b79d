"""The stance state machine and the preview horizon against the gait's closed-form timeline."""

import numpy as np
import pytest

from humoto_cli.families.walking.feet import FootParameters
from humoto_cli.families.walking.preview_horizon import WalkReferences, preview_horizon
from humoto_cli.families.walking.stance_fsm import GaitTiming, StanceFSM, StanceType

DS, LSS, RSS, TDS = StanceType.DS, StanceType.LSS, StanceType.RSS, StanceType.TDS
REFS = WalkReferences(np.array([0.1, 0.0]), np.array([0.1, 0.0]), np.zeros(2))


def timeline(fsm: StanceFSM, dt: int, until: int):
    out = []
    for _ in range(until // dt):
        out.append(fsm.type)
        fsm.shift_time(dt)
    return out


def test_default_sequence():
    g = GaitTiming()
    seen = timeline(StanceFSM(g), 100, 300 + 7 * 800 + 100 + 2900)
    expected = [DS] * 3
    ss = RSS
    for _ in range(7):
        expected += [TDS] + [ss] * 7
        ss = LSS if ss is RSS else RSS
    expected += [TDS] + [DS] * 29
    assert seen == expected


@pytest.mark.parametrize("first_ss, starts", [(StanceType.RSS, RSS), (StanceType.LSS, LSS)])
def test_first_single_support(first_ss, starts):
    fsm = StanceFSM(GaitTiming(first_ss=first_ss))
    fsm.shift_time(400)
    assert fsm.type is starts


@pytest.mark.parametrize("steps, first, last, N", [(7, 300, 2900, 16), (2, 500, 2000, 10), (0, 3000, 2900, 16), (24, 300, 2900, 16)])
def test_the_walk_stops_when_the_last_ds_cannot_fill_the_horizon(steps, first, last, N):
    g = GaitTiming(num_steps=steps, first_stance_ms=first, last_stance_ms=last, first_ss=StanceType.RSS if steps else None)
    fsm = StanceFSM(g)
    count = 0
    while fsm.preview(N * 100) is not None:
        count += 1
        fsm.shift_time(100)
    if steps:
        total = first + steps * (g.ss_ms + g.tds_ms) + g.tds_ms + last
    else:
        total = first  # no steps: the first DS is the last
    assert count == (total - N * 100) // 100 + 1


def test_one_step_is_refused():
    with pytest.raises(ValueError):
        StanceFSM(GaitTiming(num_steps=1))


def _preview(fsm, yaw_increment=0.0, left=0.0, right=0.0):
    return preview_horizon(fsm, FootParameters(), left, right, REFS, yaw_increment, 16, 100, 100)


def test_preview_intervals_cover_the_horizon_and_point_at_their_stances():
    fsm = StanceFSM(GaitTiming())
    for k in range(60):
        p = _preview(fsm)
        assert len(p.intervals) == 16
        assert sum(iv.T_ms for iv in p.intervals) == 1600  # all durations are multiples of T
        # one variable footstep per TDS interval of the horizon (not the current one)
        tds_intervals = [i for i, iv in enumerate(p.intervals) if i > 0 and p.states[iv.state - 1].type is TDS
                         and (i == 0 or p.intervals[i - 1].state != iv.state)]
        assert p.variable_steps == tds_intervals
        assert all(p.interval_state(i).type is not TDS for i in range(16))
        fsm.shift_time(100)


def test_first_interval_is_the_remainder_of_the_stance():
    fsm = StanceFSM(GaitTiming())  # a control period of 50 ms inside intervals of 100 ms
    fsm.shift_time(50)
    p = preview_horizon(fsm, FootParameters(), 0, 0, REFS, 0.0, 16, 100, 100)
    assert p.intervals[0].T_ms == 50 and all(iv.T_ms == 100 for iv in p.intervals[1:])
    assert [p.interval_state(k).type for k in range(4)] == [DS, DS, DS, RSS]  # 50 + 200 ms of DS, then the TDS
    fsm.shift_time(50)
    p = preview_horizon(fsm, FootParameters(), 0, 0, REFS, 0.0, 16, 100, 100)
    assert p.intervals[0].T_ms == 100


def test_durations_that_are_not_multiples_of_the_interval_are_refused():
    fsm = StanceFSM(GaitTiming(first_stance_ms=350, ss_ms=750))
    with pytest.raises(ValueError, match="multiple"):
        preview_horizon(fsm, FootParameters(), 0, 0, REFS, 0.0, 16, 100, 100)


def test_yaw_increments_turn_each_stepping_foot_relative_to_the_other():
    fsm = StanceFSM(GaitTiming())
    fsm.shift_time(400)  # in the first RSS: the left foot steps next
    p = _preview(fsm, yaw_increment=0.1)
    yaws = [(s.type, s.yaw) for s in p.states if s.type is not TDS]
    assert yaws[0] == (RSS, 0.0)
    assert yaws[1][0] is LSS and yaws[1][1] == pytest.approx(0.1)  # left = right + 0.1
    assert yaws[2][0] is RSS and yaws[2][1] == pytest.approx(0.2)  # right = left + 0.1
    # world-frame velocity reference follows the support's yaw
    for iv in p.intervals:
        yaw = p.states[iv.state].yaw if p.states[iv.state].type is not TDS else None
        if yaw is not None and iv.state > 1:
            assert np.linalg.norm(iv.velocity) == pytest.approx(0.1)
