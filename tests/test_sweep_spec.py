"""Sweep specs: their values (lists, linspace, logspace), the Cartesian product and the
Monte-Carlo samples, the --set text of each run, and located errors for bad specs."""

import numpy as np
import pytest

from cli_helpers import hmt, write
from humoto_cli.errors import SpecError
from humoto_cli.spec.overrides import parse_override
from humoto_cli.sweep.plan import plan, yaml_value
from humoto_cli.sweep.spec import load_sweep

HEAD = "kind: sweep\nname: s\nscenario: wpg04/walk_forward\n"


def planned(tmp_path, body: str):
    return plan(*load_sweep(write(tmp_path, HEAD + body)))


def test_the_runs_are_the_cartesian_product_first_key_slowest(tmp_path):
    p = planned(tmp_path, "parameters:\n  duration: {linspace: [1, 2, 3]}\n"
                          "  controller.tasks.cop_position.gain: {logspace: [1, 100, 3]}\n"
                          "  controller: [wpg04/controller, wpg04/controller_fixed_footsteps]\n")
    assert p.parameters == ("duration", "controller.tasks.cop_position.gain", "controller")
    assert len(p.runs) == 3 * 3 * 2
    durations = [r.values["duration"] for r in p.runs]
    assert durations == sorted(durations) and sorted(set(durations)) == [1.0, 1.5, 2.0]
    gains = sorted({r.values["controller.tasks.cop_position.gain"] for r in p.runs})
    assert np.allclose(gains, [1.0, 10.0, 100.0])
    assert {r.values["controller"] for r in p.runs[:2]} == {"wpg04/controller", "wpg04/controller_fixed_footsteps"}
    assert len({p.key(r) for r in p.runs}) == len(p.runs)
    assert all(r.seed is None for r in p.runs)


@pytest.mark.parametrize("value", [0.1 + 0.2, 1e-7, 3, -2.5, True, "wpg04/controller", "1.5", "no"])
def test_a_value_reads_back_as_itself_through_set(value):
    _, parsed, _ = parse_override(f"k={yaml_value(value)}")
    assert parsed == value and type(parsed) is type(value)


def test_the_run_overrides_are_the_set_of_each_value(tmp_path):
    p = planned(tmp_path, "parameters:\n  duration: [1.5]\n  controller: [wpg04/controller]\n")
    assert p.runs[0].overrides == ("duration=1.5", 'controller="wpg04/controller"')


def test_a_controller_next_to_the_spec_is_passed_by_its_path(tmp_path):
    (tmp_path / "mine.yaml").write_text("kind: mpc\nextends: x.yaml\n")
    p = planned(tmp_path, "parameters:\n  controller: [mine.yaml, wpg04/controller]\n")
    assert p.runs[0].values["controller"] == "mine.yaml"
    assert p.runs[0].overrides == (f'controller="{(tmp_path / "mine.yaml").resolve()}"',)
    assert p.runs[1].overrides == ('controller="wpg04/controller"',)


def test_samples_are_reproducible_by_seed_and_common_to_every_combination(tmp_path):
    body = ("parameters:\n  duration: [1.0, 2.0]\nsamples:\n  count: 4\n  seed: 3\n  seed_key: noise.seed\n"
            "  distributions:\n    controller.tasks.cop_position.gain: {normal: {mean: 12, std: 1}}\n"
            "    robot.mass: {uniform: {low: 50, high: 60}}\n")
    a, b = planned(tmp_path, body), planned(tmp_path, body)
    assert a.runs == b.runs and len(a.runs) == 8
    assert a.sampled == ("controller.tasks.cop_position.gain", "robot.mass")
    first, second = a.runs[:4], a.runs[4:]
    assert [r.seed for r in first] == [r.seed for r in second] and len({r.seed for r in first}) == 4
    assert [r.values["robot.mass"] for r in first] == [r.values["robot.mass"] for r in second]
    assert all(50 <= r.values["robot.mass"] <= 60 for r in a.runs)
    assert all(f"noise.seed={r.seed}" in r.overrides for r in a.runs)
    other = planned(tmp_path, body.replace("seed: 3", "seed: 4"))
    assert [r.seed for r in other.runs] != [r.seed for r in a.runs]


@pytest.mark.parametrize("body, where, message", [
    ("parameters:\n  duration: {linspace: [1, 2]}\n", ":5:", "linspace"),
    ("parameters:\n  duration: [1, name]\n", ":5:", "all numbers"),
    ("parameters:\n  duration: [1, 1]\n", ":5:", "twice"),
    ("parameters:\n  outcome: [1]\n", ":5:", "column"),
    ("parameters:\n  duration: {logspace: [0, 2, 3]}\n", ":5:", "> 0"),
    ("parameters:\n  duration: [1]\nmetrics: [speed]\n", ":6:", "metrics[0]"),
    ("parameters:\n  duration: [1]\nsamples: {count: 2, distributions: {duration: {normal: {mean: 1, std: 1}}}}\n", ":5:", "sampled"),
    ("samples: {count: 2, distributions: {d: {normal: {mean: 1, std: 1}, uniform: {low: 0, high: 1}}}}\n", ":4:", "exactly one"),
    ("parameters:\n  duration: [1]\nspeed: 2\n", ":6:", "unknown field"),
    ("metrics: [steps]\n", ":1:", "parameters or samples"),
])
def test_bad_specs_are_located(tmp_path, body, where, message):
    with pytest.raises(SpecError) as exc:
        load_sweep(write(tmp_path, HEAD + body))
    text = str(exc.value)
    assert f"spec.yaml{where}" in text and message in text, text


def test_the_cli_locates_a_bad_first_run_in_the_sweep_spec_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = write(tmp_path, HEAD + "parameters:\n  duration: [1.0]\n  controller.tasks.nope.gain: [2.0]\n")
    r = hmt("sweep", str(spec))
    assert r.exit_code == 1 and "Traceback" not in r.output
    assert f"{spec}:6:3: " in r.stderr and "controller.tasks.nope.gain = 2.0" in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == [spec]


def test_the_cli_refuses_a_missing_scenario_and_a_bad_output(tmp_path):
    spec = write(tmp_path, HEAD.replace("wpg04/walk_forward", "wpg04/nope") + "parameters:\n  duration: [1.0]\n")
    r = hmt("sweep", str(spec))
    assert r.exit_code == 1 and f"{spec}:3:11: scenario: no such file or shipped scenario" in r.stderr, r.stderr
    spec = write(tmp_path, HEAD + "parameters:\n  duration: [1.0]\n")
    r = hmt("sweep", str(spec), "-o", str(tmp_path / "t.csv"))
    assert r.exit_code == 1 and ".parquet" in r.stderr


def test_the_shipped_push_recovery_study():
    from humoto_cli.paths import specs_dir
    from humoto_cli.sweep.plan import check_first

    spec, doc = load_sweep(specs_dir() / "sweeps" / "push_recovery.yaml")
    p = plan(spec, doc)
    assert p.parameters == ("disturbances.0.push.velocity.1", "disturbances.0.push.at", "controller")
    pushes = sorted({r.values["disturbances.0.push.velocity.1"] for r in p.runs})
    instants = sorted({r.values["disturbances.0.push.at"] for r in p.runs})
    assert len(pushes) >= 10 and pushes[0] == 0.0 and len(instants) >= 3
    assert {r.values["controller"] for r in p.runs} == {"wpg04/controller", "wpg04/controller_fixed_footsteps"}
    check_first(p, doc)


def test_the_shipped_pepper_study_is_monte_carlo_over_noise_and_mass():
    from humoto_cli.paths import specs_dir
    from humoto_cli.sweep.plan import check_first

    spec, doc = load_sweep(specs_dir() / "sweeps" / "pepper_robustness.yaml")
    p = plan(spec, doc)
    assert p.source == "pepper/circle_fast" and p.sampled == ("plant.robot.body.mass",)
    assert spec.samples.seed_key == "disturbances.0.noise.seed" and len({r.seed for r in p.runs}) == spec.samples.count
    check_first(p, doc)
