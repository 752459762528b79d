"""Controllers are YAML: gains, levels and tasks change behaviour without Python; bad specs
are reported at their file:line:column."""

import shutil

import numpy as np
import pytest

from cli_helpers import hmt
from humoto_cli.core.hierarchy import Status
from humoto_cli.errors import SpecError
from humoto_cli.paths import specs_dir
from humoto_cli.families import load_scenario
from humoto_cli.sim.loop import collect
from walking_helpers import run, trajectory


@pytest.fixture
def copied(tmp_path):
    """The shipped wpg04 specs and robots copied, to be edited."""
    shutil.copytree(specs_dir() / "wpg04", tmp_path / "wpg04")
    shutil.copytree(specs_dir() / "robots", tmp_path / "robots")
    return tmp_path / "wpg04"


def simulate(path, *overrides):
    s = load_scenario(path, list(overrides))
    records, status = collect(s)
    assert status is Status.OPTIMAL
    return trajectory(records), records


def test_editing_a_gain_in_the_yaml_changes_the_walk(copied):
    base, _ = simulate(copied / "walk_forward.yaml")
    ctrl = copied / "controller.yaml"
    ctrl.write_text(ctrl.read_text().replace("gain: 0.707106781186548", "gain: 3.0"))
    faster, _ = simulate(copied / "walk_forward.yaml")
    # a stronger velocity task tracks 0.1 m/s better: the walk covers more ground
    assert faster[-1, 0] > base[-1, 0] + 0.05


def test_moving_a_task_to_its_own_level_changes_the_walk(copied):
    base, _ = simulate(copied / "walk_forward.yaml")
    ctrl = copied / "controller.yaml"
    text = ctrl.read_text().replace("  - [com_velocity, cop_position, cop_velocity]",
                                    "  - [com_velocity]\n  - [cop_position, cop_velocity]")
    ctrl.write_text(text)
    prioritised, records = simulate(copied / "walk_forward.yaml")
    assert len(records[0].solution.levels) == 3
    assert np.max(np.abs(prioritised - base)) > 1e-2


def test_set_overrides_reach_the_controller_and_robot():
    base = trajectory(run("walk_forward")[2])
    heavy = trajectory(run("walk_forward", "controller.tasks.cop_position.gain=1.0")[2])
    assert np.max(np.abs(heavy - base)) > 1e-2
    wide = run("walk_forward", "robot.feet.foot_length=0.3")
    assert wide[0].config.feet.foot_length == 0.3


def test_a_custom_expression_and_a_bounds_task(copied):
    ctrl = copied / "controller.yaml"
    text = ctrl.read_text().replace("tasks:\n", "expressions:\n  lateral_speed: com_velocity.y\ntasks:\n"
                                    "  lateral_limit: {expression: lateral_speed, lower: -0.01, upper: 0.01}\n")
    text = text.replace("  - [footstep_bounds, cop_bounds]", "  - [footstep_bounds, cop_bounds]\n  - [lateral_limit]")
    ctrl.write_text(text)
    x, records = simulate(copied / "walk_forward.yaml")
    for r in records:
        vy = r.program_step.expressions["com_velocity"].value(r.solution.chi)[1::2]
        # a soft level of its own: satisfied when possible, least violated otherwise
        assert r.solution.levels[1].objective == pytest.approx(
            float(np.sum(np.maximum(np.abs(vy) - 0.01, 0.0) ** 2)), abs=1e-12)


@pytest.mark.parametrize("mode", ["solution", "active_set", "none"])
def test_every_hot_start_gives_the_same_walk(mode):
    """As the original's regression test does for its hot-start variants: the same walk."""
    both = run("walk_forward")[2]
    other = run("walk_forward", f"controller.solver.hot_start={mode}")[2]
    assert np.max(np.abs(trajectory(other) - trajectory(both))) <= 1e-9
    if mode == "none":
        assert sum(r.solution.iterations for r in both) < sum(r.solution.iterations for r in other)


def test_a_subsampled_control_period():
    s, sim, records, status = run("walk_forward", "controller.horizon.T_s=0.05")
    assert status is Status.OPTIMAL and len(records) == 2 * 73 + 1
    assert [r.t for r in records[:3]] == [0.0, 0.05, 0.1]
    assert records[1].preview.intervals[0].T_ms == 50  # the rest of the current interval
    full = trajectory(run("walk_forward")[2])
    half = trajectory(records)[::2]
    assert np.max(np.abs(half[:, 0] - full[:, 0])) < 0.01  # the same walk, re-planned twice as often


@pytest.mark.parametrize("edit, where, message", [
    ("expression: com_velocity, track", "expression: com_speed, track", "unknown expression 'com_speed'"),
    ("within: cop_support", "within: support", "unknown region 'support'"),
    ("track: walk_velocity", "track: walk_speed", "unknown reference 'walk_speed'"),
    ("horizon: {N: 16, T: 0.1}", "horizon: {N: 16, T: 0.1, T_s: 0.03}", "not a multiple"),
    ("single_support: 0.7", "single_support: 0.75", "not a multiple of the sampling interval"),
    ("  - [com_velocity, cop_position, cop_velocity]", "  - [com_velocity, cop_position, cop_velocity, nothing]", "unknown task 'nothing'"),
    ("steps: 7", "steps: 1", "exactly one step"),
    ("gain: 0.223606797749979", "gain: -1", "greater than 0"),
    ("expression: cop_velocity, track", "expression: cop_velocity * cop, track", "only a number may multiply"),
])
def test_bad_controllers_are_located(copied, edit, where, message):
    ctrl = copied / "controller.yaml"
    text = ctrl.read_text()
    assert edit in text
    text = text.replace(edit, where, 1)
    ctrl.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if where.split("\n")[-1].strip() in l)
    r = hmt("simulate", str(copied / "walk_forward.yaml"))
    assert r.exit_code == 1, r.output
    assert message in r.stderr and f"controller.yaml:{line}:" in r.stderr
    assert "Traceback" not in r.stderr


def test_an_expression_error_points_at_its_column(copied):
    ctrl = copied / "controller.yaml"
    text = ctrl.read_text().replace("expression: cop_velocity, track", "expression: cop_velocity + $, track")
    ctrl.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "$" in l)
    col = text.splitlines()[line - 1].index("$") + 1
    r = hmt("simulate", str(copied / "walk_forward.yaml"))
    assert r.exit_code == 1 and f"controller.yaml:{line}:{col}: tasks.cop_velocity.expression: unexpected character '$'" in r.stderr


def test_scenario_errors_are_located(copied):
    sc = copied / "walk_forward.yaml"
    sc.write_text(sc.read_text().replace("com_velocity: [0.1, 0.0]", "com_velocity: [0.1]", 1))
    r = hmt("simulate", str(sc))
    assert r.exit_code == 1 and "walk_forward.yaml:6:" in r.stderr and "references.com_velocity" in r.stderr
    sc.write_text("kind: scenario\ncontroller: missing.yaml\nreferences: {com_velocity: [0, 0]}\n")
    r = hmt("simulate", str(sc))
    assert r.exit_code == 1 and "walk_forward.yaml:2:13: controller: no such file: missing.yaml" in r.stderr
    r = hmt("simulate", "wpg04/walk_forward", "--set", "overrides.gait.steps=1")
    assert r.exit_code == 1 and "--set overrides.gait.steps=1: " in r.stderr
    r = hmt("simulate", "wpg04/walk_forward", "--backend", "nope")
    assert r.exit_code == 1 and "--set controller.solver.backend=nope: solver.backend:" in r.stderr
    r = hmt("simulate", "wpg04/walk_forward", "--set", "robot.feet.foot_width=-1")
    assert r.exit_code == 1 and "--set robot.feet.foot_width=-1: feet.foot_width: Input should be greater than 0" in r.stderr


def test_a_scenario_override_error_points_at_the_override(copied):
    sc = copied / "rotating_feet.yaml"
    text = sc.read_text().replace("gait.yaw_increment: 0.1", "gait.yaw_increment: fast")
    sc.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "fast" in l)
    r = hmt("simulate", str(sc))
    assert r.exit_code == 1 and f"rotating_feet.yaml:{line}:" in r.stderr and "gait.yaw_increment" in r.stderr


def test_the_initial_stance_must_be_the_gaits_first(copied):
    with pytest.raises(SpecError, match="initial stance 'lss'"):
        load_scenario(copied / "walk_forward.yaml", ["robot.initial_state.stance=lss"])


def test_the_compiler_detects_sparsity_and_bound_types():
    from humoto_cli.core.task import BoundType, Sparsity

    r = run("walk_forward")[2][20]  # a single support, with two variable footsteps
    h, _ = run("walk_forward")[0].program.hierarchy(r.program_step)
    tasks = {e.task.name: e.task for lv in h.levels for e in lv.entries}
    assert tasks["cop_bounds"].sparsity is Sparsity.SELECTION and tasks["cop_bounds"].bound_type is BoundType.BOTH
    assert tasks["footstep_bounds"].sparsity is Sparsity.SELECTION and tasks["footstep_bounds"].is_simple
    assert tasks["cop_position"].sparsity is Sparsity.WEIGHTED and tasks["cop_position"].bound_type is BoundType.ZERO
    assert tasks["com_velocity"].sparsity is Sparsity.DENSE and tasks["com_velocity"].bound_type is BoundType.EQUAL


def test_variants_record_every_file_and_refuse_cycles(copied):
    s = load_scenario(copied / "terminal_constraint.yaml")
    assert {k: v.name for k, v in s.files.items()} == {
        "scenario.yaml": "terminal_constraint.yaml", "robot.yaml": "hrp2.yaml",
        "controller.yaml": "controller_terminal.yaml", "controller.extends.yaml": "controller.yaml"}
    ctrl = copied / "controller.yaml"
    ctrl.write_text(ctrl.read_text().replace("kind: mpc\n", "kind: mpc\nextends: controller_terminal.yaml\n"))
    with pytest.raises(SpecError, match="extends itself"):
        load_scenario(copied / "terminal_constraint.yaml")


def test_scheduled_references_initial_state_and_output(copied, tmp_path):
    sc = copied / "walk_in_place.yaml"
    base = sc.read_text() + ("initial_state:\n  com: {position: [0.01, 0.0, 0.814]}\n"
                             "  feet: {left: {position: [0.0, 0.095, 0.0]}, right: {position: [0.0, -0.095, 0.0]}}\n"
                             "output: {preview: false}\n")
    sc.write_text(base)
    constant, _ = simulate(sc)
    sc.write_text(base.replace("  com_velocity: [0.0, 0.0]",
                               "  com_velocity: [{at: 0.0, value: [0.0, 0.0]}, {at: 3.0, value: [0.1, 0.0]}]"))
    scheduled, records = simulate(sc)
    assert records[0].state.cstate[0] == 0.01  # the scenario's initial state
    t = np.array([r.t for r in records])
    # the preview uses the reference of the current time: identical until 3 s, then walking on
    assert np.array_equal(scheduled[t < 3.0], constant[t < 3.0])
    assert scheduled[-1, 0] > constant[-1, 0] + 0.1
    for r in records:
        if r.t >= 3.0 and r.preview.interval_state(0).type.value in ("lss", "rss") and r.preview.M == 2:
            assert r.preview.intervals[0].velocity == pytest.approx([0.1, 0.0])
    out = tmp_path / "run.mcap"
    assert hmt("simulate", str(sc), "-o", str(out)).exit_code == 0
    from mcap.reader import make_reader
    with open(out, "rb") as f:
        summary = make_reader(f).get_summary()
    counts = {summary.channels[c].topic: n for c, n in summary.statistics.channel_message_counts.items()}
    n = len(records) + 1  # and the state after the last step
    assert counts == {"/hmt/state": n, "/hmt/run": 1, "/tf": n, "/scene": n}  # no preview
