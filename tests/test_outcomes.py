"""Every run ends with an outcome (completed, fell, diverged, infeasible, solver_failed):
the criteria on constructed cases, exit code 3 and a log kept up to the event, the metrics
against the records, and ``run_outcome`` equal to ``hmt simulate --json``."""

import json
from dataclasses import replace

import numpy as np
import pytest

from cli_helpers import hmt
from humoto_cli.families import load_scenario
from humoto_cli.families.walking.outcome import margin, outside
from humoto_cli.paths import resolve_spec
from humoto_cli.sim.loop import Collect, run
from humoto_cli.sim.outcome import KEYS, run_outcome
from test_simulation_log import read

DIVERGING = [("wpg04/walk_forward", ["controller.hierarchy=[[cop_bounds]]"]),
             ("wpg04/fixed_footsteps", ["robot.feet.foot_length=1e-4"])]


def simulate_json(source, overrides, *extra):
    r = hmt("simulate", source, *[a for o in overrides for a in ("--set", o)], "--json", *extra)
    return r.exit_code, json.loads(r.stdout)


@pytest.mark.parametrize("source, overrides", DIVERGING)
def test_runs_that_ran_away_are_not_completed_and_exit_3(source, overrides, tmp_path):
    out = tmp_path / "run.mcap"
    code, summary = simulate_json(source, overrides, "-o", str(out))
    assert code == 3 and summary["status"] == "optimal" and summary["outcome"] in ("fell", "diverged")
    # the log ends at the event: its last state is the one that failed, /hmt/run says how
    _, messages, _, _ = read(out)
    states = [m for _, m in messages["/hmt/state"]]
    assert states[-1]["t"] == summary["outcome_t"] and states[-1]["step"] == summary["outcome_step"] == summary["steps"] - 1
    assert messages["/hmt/run"][-1][1]["outcome"] == summary["outcome"]
    c = np.array(states[-1]["com"]["position"][:2])
    assert np.all(np.abs(c) < 2.0)  # stopped near the event, not at 1e9 m


def _capture_points(records):
    return [outside(r.state.cstate[[0, 3]] + r.state.cstate[[1, 4]] / np.sqrt(9.8 / r.state.com_height), r.support)
            for r in records]


def test_a_walking_robot_falls_when_its_capture_point_stays_out_of_reach_longer_than_a_step():
    s = load_scenario(resolve_spec("wpg04/push_recovery"), ["disturbances.0.push.velocity=[0, 0.4]",
                                                            "outcome.fall_distance=10", "outcome.divergence_distance=100"])
    keep = Collect()
    outcome = run(s, [keep])
    assert outcome.outcome == "fell" and "capture point" in outcome.message
    # independently: the capture point out of the support by more than the step length (0.2 m)
    # continuously for one step (0.8 s) ends the run, and not before
    out = np.array(_capture_points(keep.records)) > 0.2
    first = next(i for i in range(len(out)) if out[i:].all())
    assert outcome.t == pytest.approx(keep.records[first].t + 0.8) and outcome.step == len(keep.records) - 1


@pytest.mark.parametrize("source, overrides, outcome", [
    ("wpg04/push_recovery", ["disturbances.0.push.velocity=[0, 0.5]"], "fell"),  # too strong to step out of
    ("wpg04/push_recovery", ["disturbances.0.push.velocity=[0, 0]"], "completed"),
    ("wpg04/walk_forward", ["disturbances=[{push: {at: 1, velocity: [0, 10]}}]"], "diverged"),  # 1 m off in one period
    ("pepper/line", ["disturbances=[{push: {at: 1, velocity: [1.5, 0]}}]"], "fell"),
    ("pepper/line", ["disturbances=[{push: {at: 1, velocity: [0.05, 0]}}]"], "completed"),
    ("wpg04/walk_forward", ["controller.tasks.far={expression: cop_local, equals: 1.0}",
                            "controller.hierarchy=[[cop_bounds, far], [com_velocity]]", "controller.solver.method=qp"], "infeasible"),
    ("wpg04/walk_forward", ["controller.solver.max_iterations=1"], "solver_failed"),
])
def test_each_outcome_on_a_constructed_case(source, overrides, outcome):
    result = run_outcome(source, overrides)
    assert result["outcome"] == outcome, result["message"]
    assert (result["message"] == "") == (outcome == "completed")


def test_a_state_that_is_not_finite_diverged():
    s = load_scenario(resolve_spec("wpg04/walk_forward"))
    keep = Collect()
    run(s, [keep], max_steps=3)
    r = keep.records[2]
    bad = replace(r, state=replace(r.state, cstate=r.state.cstate * np.nan))
    assert s.family.criteria(s).check(bad) == ("diverged", "the CoM state is not finite")


def test_the_criteria_thresholds_are_spec_fields():
    strong = ["disturbances.0.push.velocity=[0, 0.3]"]
    default = run_outcome("wpg04/push_recovery", strong)
    later = run_outcome("wpg04/push_recovery", strong + ["outcome.fall_distance=0.4", "outcome.fall_time=100"])
    assert default["outcome"] == later["outcome"] == "fell" and later["outcome_t"] > default["outcome_t"]
    assert "fall_distance 0.25 m" in default["message"] and "fall_distance 0.4 m" in later["message"]
    earlier = run_outcome("wpg04/push_recovery", strong + ["outcome.divergence_distance=0.2"])
    assert earlier["outcome"] == "diverged" and "divergence_distance 0.2 m" in earlier["message"]
    assert run_outcome("pepper/line", ["disturbances=[{push: {at: 1, velocity: [1.5, 0]}}]", "outcome.cop_tolerance=10"]
                       )["outcome"] == "completed"


def test_the_metrics_are_those_of_the_records():
    s = load_scenario(resolve_spec("wpg04/walk_forward"))
    keep = Collect()
    outcome = run(s, [keep])
    every = keep.records + [keep.last]
    assert outcome.metrics["max_cop_margin"] == min(margin(r.cop, r.support) for r in every)
    assert outcome.metrics["max_capture_point_error"] == max(_capture_points(every))
    errors = [r.state.cstate[[1, 4]] - r.program_step.references["walk_velocity"][:2] for r in keep.records]
    assert outcome.metrics["tracking_rms"] == pytest.approx(np.sqrt(np.mean([e @ e for e in errors])), rel=1e-12)
    assert 0 < outcome.metrics["max_cop_margin"] < 0.03  # inside the foot (the CoP rides near its edges)


@pytest.mark.parametrize("source, overrides", [("wpg04/push_recovery", ["controller=controller_fixed_footsteps.yaml"]),
                                               ("pepper/line", ["disturbances=[{noise: {std: {base_velocity: 0.01}, seed: 2}}]"])])
def test_run_outcome_gives_what_simulate_json_prints(source, overrides):
    code, summary = simulate_json(source, overrides)
    result = run_outcome(source, overrides)
    assert list(result) == list(KEYS)
    printed = {"outcome": summary["outcome"], "outcome_t": summary["outcome_t"], "outcome_step": summary["outcome_step"],
               "message": summary["message"], **summary["metrics"]}
    timing = {"step_median_s"}  # a wall time
    assert {k: v for k, v in result.items() if k not in timing} == {k: printed[k] for k in KEYS if k not in timing}
    assert result["step_median_s"] > 0 and code == (0 if result["outcome"] == "completed" else 3)
    # a compiled scenario runs again, the same
    compiled = load_scenario(resolve_spec(source), overrides)
    again = [run_outcome(compiled) for _ in range(2)]
    assert all({k: v for k, v in a.items() if k not in timing} == {k: v for k, v in result.items() if k not in timing}
               for a in again)
    with pytest.raises(ValueError):
        run_outcome(compiled, ["outcome.fall_time=1"])
