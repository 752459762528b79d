"""Every shipped WPG v.04 scenario, at every control step: the physics and the plan's bounds
hold, the solver is optimal; the original's regression values are reproduced."""

import math

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Status
from humoto_cli.families.walking.messages import state_message
from humoto_cli.families.walking.feet import rotation
from humoto_cli.families.walking.stance_fsm import StanceType
from walking_helpers import SCENARIOS, run, trajectory


@pytest.mark.parametrize("name", SCENARIOS)
def test_invariants_at_every_step(name):
    s, sim, records, status = run(name)
    assert status is Status.OPTIMAL and len(records) > 50
    feet = s.config.feet
    w = math.sqrt(s.config.gravity / s.initial.com_height)
    for r in records:
        assert r.solution.status is Status.OPTIMAL
        m = state_message(r)
        # the CoP at t lies in the support that holds it, in that support's frame
        sup = m["support"]
        local = rotation(sup["frame"]["yaw"]).T @ (np.array(m["cop"]) - sup["frame"]["position"])
        assert np.all(local >= np.array(sup["cop_lower"]) - 1e-9) and np.all(local <= np.array(sup["cop_upper"]) + 1e-9)
        # the logged CoM and CoP satisfy the ZMP relation z = c - c̈ / ω² (the CoP is the plan's)
        c = m["com"]
        zmp = np.array(c["position"][:2]) - np.array(c["acceleration"][:2]) / w**2
        assert zmp == pytest.approx(m["cop"], abs=1e-9)
        # planned footsteps, each in the frame of the preceding support, respect the foot geometry
        plan, p = r.plan(), r.preview
        prev = r.state.support_position()
        for j, step in enumerate(plan["footsteps"]):
            frame = p.step_frames()[j]
            local = rotation(frame).T @ (step - prev)
            kind = p.step_state(j)
            previous = kind.stance.previous_non_tds
            if kind.type is StanceType.DS or previous is StanceType.DS:  # to / from an aligned DS: fixed
                left = kind.type is StanceType.LSS or (kind.type is StanceType.DS and previous is StanceType.RSS)
                assert local == pytest.approx([0.0, (1 if left else -1) * feet.default_feet_distance / 2], abs=1e-9)
            else:
                side = 1 if kind.type is StanceType.LSS else -1
                assert abs(local[0]) <= feet.max_step_length + 1e-9
                assert feet.min_feet_distance - 1e-9 <= side * local[1] <= feet.max_feet_distance + 1e-9
            prev = step
        # planned CoP of every interval inside its support rectangle
        for k in range(len(p.intervals)):
            st = p.interval_state(k)
            lo, hi = st.cop_bounds
            zk = r.solution.chi[2 * k: 2 * k + 2]
            assert np.all(zk >= lo - 1e-9) and np.all(zk <= hi + 1e-9)


# The original's regression references (bip-team/humoto, modules/wpg04/tests/regression_test_000.ref,
# regression_test_001.ref and regression_test_007.ref (terminal constraint on the first level and on a
# level of its own, both against one reference), Apache-2.0): the model state after the last control
# step, compared there at a relative tolerance of 1e-8.  CoM [x ẋ ẍ y ẏ ÿ], feet left and right [x, y], yaw.
TERMINAL = ([0.27365037596705, 1.28994716546982e-05, -5.9187446461717e-05,
             -0.000312267493227869, 0.00103221375474392, -0.00344220738007947],
            [0.273652907706908, 0.0949999999999999], [0.273652907706908, -0.0950000000000001], 0.0)
ORIGINAL = {
    "walk_forward": ([0.262999265093656, 8.82425200629533e-06, -4.76982938524273e-05,
                      -0.000323456047035443, 0.00105874708409678, -0.00350181010745319],
                     [0.263000357586171, 0.095], [0.263000357586171, -0.095], 0.0),
    "fixed_footsteps": ([1.19994983363974, 0.00016559969889951, -0.000552636899708858,
                         -0.000323456047035442, 0.00105874708409677, -0.00350181010745318],
                        [1.2, 0.095], [1.2, -0.095], 0.0),
    "rotating_feet": ([0.250313592893102, -0.000601380154594655, 0.00197307340919517,
                       0.0609130270768275, 0.000866158154986744, -0.00287624658541263],
                      [0.196487446001621, 0.139583539452405], [0.303769515946678, -0.0172302273804343], 0.6),
    "hrp4_walk_in_place": ([0.0, 0.0, 0.0, -0.000222245614842924, 0.000755931851467738, -0.00259779218711291],
                           [0.0, 0.0784499999998061], [0.0, -0.0784500000001939], 0.0),
    "terminal_constraint": TERMINAL,
    "terminal_constraint_3_levels": TERMINAL,
}
ORIGINAL_FIRST_COP = {"walk_forward": [2.86938617838471e-06, -3.25914115793369e-05],
                      "fixed_footsteps": [-4.263662676488889e-06, -3.259141157964852e-05],
                      "rotating_feet": [3.55815085220999e-06, -3.23910400261461e-05],
                      "hrp4_walk_in_place": [0.0, -2.34349880842839e-05],
                      "terminal_constraint": [2.38444191925549e-06, -2.635353329052481e-05],
                      "terminal_constraint_3_levels": [2.38444191925549e-06, -2.635353329052481e-05]}


@pytest.mark.parametrize("name", sorted(ORIGINAL))
def test_reproduces_the_original_implementation(name):
    _, sim, records, _ = run(name)
    com, left, right, yaw = ORIGINAL[name]
    state = sim.state
    got = np.concatenate([state.cstate, state.feet["left"].position[:2], state.feet["right"].position[:2]])
    ref = np.concatenate([com, left, right])
    assert np.linalg.norm(got - ref) <= 1e-10 * np.linalg.norm(ref)  # measured: 2e-15 .. 3e-12
    assert state.feet["left"].yaw == pytest.approx(yaw) and state.feet["right"].yaw == pytest.approx(yaw)
    assert state.stance is StanceType.DS and len(records) == 74
    assert records[-1].solution.chi[:2] == pytest.approx(ORIGINAL_FIRST_COP[name], rel=1e-6, abs=1e-12)


@pytest.mark.parametrize("name, other", [("walk_forward", "proxsuite"), ("rotating_feet", "piqp"), ("turn", "proxsuite")])
def test_two_backends_give_the_same_trajectory(name, other):
    a = trajectory(run(name)[2])
    b = trajectory(run(name, f"controller.solver.backend={other}")[2])
    assert a.shape == b.shape and np.max(np.abs(a - b)) <= 1e-7


def test_terminal_constraint_on_its_own_level_is_the_same_walk():
    a = trajectory(run("terminal_constraint")[2])
    b = trajectory(run("terminal_constraint_3_levels")[2])
    assert a.shape == b.shape and np.max(np.abs(a - b)) <= 1e-6
    # and the terminal constraint holds at every step: zero capture-point velocity at the horizon's end
    for r in run("terminal_constraint_3_levels")[2]:
        e = r.program_step.expressions["capture_point_velocity_end"]
        assert e.value(r.solution.chi) == pytest.approx([0.0, 0.0], abs=1e-9)
    # it changes the walk with respect to Hierarchy00
    assert np.max(np.abs(a - trajectory(run("walk_forward")[2]))) > 1e-3


def test_standing_still_stays_at_rest_and_leaning_stays_balanced():
    _, sim, records, _ = run("stand_still")
    assert len(records) == 285  # 30 s of DS minus the 1.6 s horizon, every 0.1 s
    assert np.max(np.abs(trajectory(records))) == 0.0
    _, sim, records, _ = run("stand_lean_forward")
    x = trajectory(records)
    assert x[-1, 0] > 0.0 and np.all(x[:, 6] <= 0.1372 / 2 + 1e-9)  # CoP never beyond the toes
    assert abs(x[-1, 1]) < 1e-6  # the CoM comes to rest leaning forward instead of falling


def test_turn_ends_facing_left_after_ninety_degrees():
    _, sim, records, _ = run("turn")
    assert sim.state.feet["left"].yaw == pytest.approx(math.pi / 2)
    assert sim.state.feet["right"].yaw == pytest.approx(math.pi / 2)
    left, right = sim.state.feet["left"].position, sim.state.feet["right"].position
    # facing +y, the left foot is on the -x side of the right foot, at the default distance
    assert left[:2] - right[:2] == pytest.approx([-0.19, 0.0], abs=1e-9)


def test_long_walk_is_periodic_and_its_steps_match_its_speed():
    """With the original's gains (CoP centring weighted 300 times the velocity) the walk
    settles at about half of the 0.2 m/s reference (0.107 m/s, as the original's 0.1 m/s walk
    covers 0.263 m); the steady walk is periodic and its step length is speed x step period."""
    _, sim, records, _ = run("long_walk")
    t = np.array([r.t for r in records])
    x = trajectory(records)[:, 0]
    steady = (t > 3.0) & (t < 18.0)
    speed, _ = np.polyfit(t[steady], x[steady], 1)
    assert 0.05 < speed < 0.2
    period = 0.8  # single support + TDS
    lag = round(period / 0.1)
    dx = x[lag:] - x[:-lag]
    assert np.ptp(dx[steady[lag:] & steady[:-lag]]) < 1e-3  # one step period later: the same advance
    advances = np.diff(sorted({round(f[0], 9) for r in records for f in [r.state.feet["left"].position]}))
    assert np.median(advances) == pytest.approx(2 * speed * period, rel=0.05)


def test_the_swing_foot_rises_to_the_step_height_and_lands_on_the_plan():
    _, sim, records, _ = run("walk_forward")
    swings = [r for r in records if r.swing is not None]
    assert len(swings) == 7 * 7  # 7 single supports of 7 control steps each
    heights = [r.swing[1].position[2] for r in swings]
    assert max(heights) <= 0.07 + 1e-12 and min(heights) >= 0.0
    # each foot lands where the last plan of its swing put it, on the ground, at rest
    landed = 0
    for before, after in zip(records, records[1:]):
        if before.swing is not None and after.swing is None:
            side, sw = before.swing
            foot = after.state.feet[side].position
            assert foot[2] == 0.0
            if before.preview.step_state(0).type is not StanceType.DS:
                assert foot[:2] == pytest.approx(before.plan()["footsteps"][0], abs=1e-12)
            # the swing was one control period from it: moving towards it
            assert np.linalg.norm(foot[:2] - sw.position[:2]) <= np.linalg.norm(foot[:2] - before.state.feet[side].position[:2]) + 1e-12
            landed += 1
    assert landed == 7
