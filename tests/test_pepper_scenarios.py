"""Pepper's shipped scenarios in closed loop: the bounds at every step, velocity tracking,
agreement of the model versions, position mode, wheel saturation, the log and the CLI."""

import json

import numpy as np
import pytest
from mcap.reader import make_reader

from cli_helpers import hmt
from humoto_cli.mpc.frames import rotations
from humoto_cli.families.pepper.two_point_mass import VERSIONS
from humoto_cli.paths import specs_dir
from humoto_cli.sim.conditioning import condition_numbers
from humoto_cli.families import load_scenario
from humoto_cli.sim.loop import collect

SCENARIOS = ["stand", "line", "circle", "circle_fast", "straight_fast", "circles", "s_curve", "figure_eight",
             "rotate_in_place", "stop", "go_to"]
_RUNS: dict = {}


def run(name: str, *overrides: str):
    key = (name, overrides)
    if key not in _RUNS:
        s = load_scenario(specs_dir() / "pepper" / f"{name}.yaml", list(overrides))
        _RUNS[key] = (s, *collect(s))
    return _RUNS[key]


def positions(records) -> np.ndarray:
    return np.array([np.concatenate([r.state.base.ravel(), r.state.body.ravel(), [r.state.yaw]]) for r in records])


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_step_keeps_the_cop_velocity_acceleration_and_body_within_bounds(name):
    s, records, status = run(name)
    assert status.value == "optimal"
    assert len(records) == int(np.ceil(round(s.plan.duration * 1000) / s.config.Ts_ms))
    lim, tol = s.config.limits, 1e-9
    for r in records:
        b, d = r.state.base, r.state.body
        assert r.solution.status.value == "optimal"
        assert r.state.yaw == pytest.approx(s.initial.yaw + s.plan.turned(0.0, r.t), abs=1e-12)  # the commanded heading
        assert np.all(np.abs(r.cop - b[:, 0]) <= lim.cop_half_side + tol), r.t  # CoP in the square of the support
        assert np.all(np.abs(b[:, 1]) <= lim.velocity + tol) and np.all(np.abs(b[:, 2]) <= lim.acceleration + tol), r.t
        offset = rotations([r.state.yaw])[0].T @ (d[:, 0] - b[:, 0])  # base frame
        assert np.all(offset >= lim.body_lower - tol) and np.all(offset <= lim.body_upper + tol), r.t
        # the logged CoP is the moment balance of the two masses
        M = s.config.model
        cop = (M.base_mass * (b[:, 0] - M.base_height * b[:, 2] / M.gravity)
               + M.body_mass * (d[:, 0] - M.body_height * d[:, 2] / M.gravity)) / (M.base_mass + M.body_mass)
        assert np.allclose(r.cop, cop, atol=1e-14)


@pytest.mark.parametrize("name, worst, typical", [
    ("line", 3e-5, 1e-6), ("circle", 3e-5, 1e-5), ("s_curve", 3e-5, 3e-5), ("rotate_in_place", 1e-7, 1e-12),
    ("straight_fast", 1e-12, 1e-12), ("figure_eight", 5e-3, 1e-4), ("circles", 1e-2, 5e-4)])
def test_in_steady_motion_the_base_moves_at_the_reference_velocity_clipped_to_its_square(name, worst, typical):
    """From 3 s after a segment starts to one horizon (1.5 s) before it ends, the base
    velocity is the commanded one rotated to the world, clipped to the nominal square (the
    0.4 and 0.5 m/s demos exceed its ±0.354 m/s per axis).  Turning at 0.4 m/s the velocity
    enters and leaves the square's corners: the MPC previews that, its worst deviation from
    the clipped command is a few mm/s, the typical (median) one much less."""
    s, records, _ = run(name)
    v_max = s.config.limits.velocity
    errors = []
    for i, seg in enumerate(s.plan.segments):
        if seg.velocity is None:
            continue
        t0, t1 = s.plan.starts[i] + 3.0, s.plan.starts[i + 1] - 1.5
        errors += [np.linalg.norm(r.state.base[:, 1] - np.clip(rotations([r.state.yaw])[0] @ seg.velocity, -v_max, v_max))
                   for r in records if t0 <= r.t < t1]
    assert len(errors) > 20
    assert max(errors) <= worst and np.median(errors) <= typical


@pytest.mark.parametrize("name", ["circle_fast", "s_curve"])
def test_the_well_conditioned_versions_produce_the_same_closed_loop(name):
    """basic, v1, v1_sparse and v3 solve the same physical problem: base, body and heading
    agree at every step to 1e-9 m (circle_fast saturates the velocity bounds)."""
    _, ref, _ = run(name)
    for version in ("basic", "v1", "v3"):
        _, records, status = run(name, f"controller.model.version={version}")
        assert status.value == "optimal" and len(records) == len(ref)
        assert np.abs(positions(records) - positions(ref)).max() <= 1e-9, version


@pytest.mark.parametrize("mode", ["none", "solution_and_active_set", "active_set"])
def test_hot_starting_changes_the_work_not_the_answer(mode):
    """The objective level is strictly convex (both jerks are penalised): every start gives
    the same closed loop; the start changes only the work (the shipped controller starts
    from the shifted solution, which needs no more iterations than a cold start)."""
    _, ref, _ = run("circle_fast")
    _, records, status = run("circle_fast", f"controller.solver.hot_start={mode}")
    assert status.value == "optimal" and np.abs(positions(records) - positions(ref)).max() <= 1e-9
    if mode == "none":
        assert sum(r.solution.iterations for r in records) >= sum(r.solution.iterations for r in ref)


def test_version_2_is_numerically_singular_and_the_others_are_not():
    """The manual rejected version 2 for its conditioning: its objective Hessian has a
    condition number beyond 1/ε, so its solutions are not determined in double precision
    (its closed loop departs from the others'); the other versions stay below 1e9."""
    s = load_scenario(specs_dir() / "pepper" / "circle.yaml")
    kappa = {}
    for version in VERSIONS:
        s = load_scenario(specs_dir() / "pepper" / "circle.yaml", [f"controller.model.version={version}"])
        step = s.model().form()
        kappa[version] = condition_numbers(s.program.hierarchy(step)[0])[0]
    assert kappa["v2"] > 1 / np.finfo(float).eps
    assert all(kappa[v] < 1e9 for v in VERSIONS if v != "v2")
    assert kappa["v1"] == pytest.approx(kappa["v1_sparse"], rel=1e-6)  # the same problem, permuted


def test_position_mode_reaches_and_holds_the_target():
    s, records, status = run("go_to")
    last = records[-1].state
    assert status.value == "optimal"
    assert np.allclose(last.base[:, 0], [1.0, 0.5], atol=1e-4) and np.allclose(last.base[:, 1], 0.0, atol=1e-3)
    assert last.yaw == pytest.approx(0.0625 * 7.9)


def test_sub_sampled_control_tracks_the_same_motion():
    """The real controller runs at T_s = 10 ms: the same horizon, advanced by T_s."""
    s, records, status = run("line", "controller.horizon.T_s=0.01")
    assert status.value == "optimal" and len(records) == 990
    v = np.array([r.state.base[0, 1] for r in records if 3.0 <= r.t < 8.4])
    assert np.abs(v - 0.1).max() < 2e-4


def test_wheel_speeds_follow_the_base_and_saturate_beyond_the_geometric_limit():
    """straight_fast with the velocity square widened to ±0.5 m/s per axis: the base reaches
    0.5 m/s, where the front wheels exceed 6.28319 rad/s (their limit is 0.49998 m/s) and the
    back wheel does not turn."""
    s, records, status = run("straight_fast", "robot.base.max_velocity=0.7071067811865476")
    assert status.value == "optimal"
    v_limit = 0.07 * 6.28319 / np.sin(1.07519348146676)
    T = s.config.wheel_matrix
    for r in records:
        v_base = rotations([r.state.yaw])[0].T @ r.state.base[:, 1]
        assert np.allclose(r.wheels, T @ [*v_base, r.angular_velocity], atol=1e-12)
        assert r.wheels_saturated.tolist() == [abs(v_base[0]) > v_limit] * 2 + [False], r.t
    assert sum(r.wheels_saturated[0] for r in records) > 30


def test_simulate_writes_the_pepper_state_channel(tmp_path):
    out = tmp_path / "line.mcap"
    r = hmt("simulate", "pepper/line", "-o", str(out), "--json")
    assert r.exit_code == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["status"] == "optimal" and summary["steps"] == 99 and summary["scenario"] == "line"
    states = []
    with open(out, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(topics=["/hmt/state", "/hmt/preview"]):
            if channel.topic == "/hmt/state":
                assert schema.name == "hmt.pepper.State"
                states.append(json.loads(message.data))
            else:
                plan = json.loads(message.data)
                assert len(plan["base"]) == len(plan["yaw"]) == 15
    assert len(states) == 99 + 1 and states[-1] == summary["final"] and "solver" not in states[-1]  # + the state after the last step
    st = states[50]
    assert set(st) == {"t", "step", "base", "body", "cop", "wheels", "solver"}
    assert len(st["base"]["position"]) == 2 and len(st["body"]["position"]) == 3 and st["body"]["position"][2] == 0.75
    assert len(st["wheels"]["velocity"]) == 3 and st["wheels"]["saturated"] == [False] * 3
    assert st["base"]["velocity"][0] == pytest.approx(0.1, abs=1e-4)


def test_analyze_reports_condition_numbers_and_agreement():
    r = hmt("analyze", "pepper/circle", "--versions", "basic,v1_sparse,v3", "--json")
    assert r.exit_code == 0, r.stderr
    report = {v["version"]: v for v in json.loads(r.stdout)["versions"]}
    assert set(report) == {"basic", "v1_sparse", "v3"}
    for v in report.values():
        assert v["status"] == "optimal" and v["steps"] == 99 and v["max_deviation_m"] <= 1e-9
        assert 1.0 <= v["hessian_condition"]["median"] <= v["hessian_condition"]["max"] < 1e9
    table = hmt("analyze", "specs/pepper/controller.yaml", "--versions", "v1")
    assert table.exit_code == 0 and "v1" in table.stdout


@pytest.mark.parametrize("args, message", [
    (["simulate", "pepper/line", "--set", "controller.model.version=v4"], "model.version"),
    (["simulate", "pepper/line", "--set", "motion.0.position=[1, 2]"], "a velocity or a position, not both"),
    (["simulate", "pepper/line", "--set", "robot.base.support_radius=-1"], "support_radius"),
    (["analyze", "wpg04/walk_forward"], "the walking family has none (families with variants: pepper)"),
    (["analyze", "pepper/line", "--versions", "v7"], "unknown version 'v7'"),
])
def test_bad_input_is_located_and_exits_1(args, message):
    r = hmt(*args)
    assert r.exit_code == 1 and message in r.stderr and "Traceback" not in r.stderr, r.stderr
