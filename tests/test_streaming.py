"""The loop streams: no step's record outlives the next step, no step makes reference cycles,
the garbage collector stays on, and the last message is the state after the last step."""

import gc
import json
import weakref

import pytest

from cli_helpers import hmt
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import Callback, collect, run

CASES = [("wpg04/walk_forward", []), ("wpg03/leader", []), ("pepper/stand", ["motion.0.duration=30"]),
         ("pepper/circle", ["controller.model.version=v3"]), ("linear/double_integrator", [])]


@pytest.mark.parametrize("name, overrides", CASES)
def test_records_do_not_outlive_their_step(name, overrides):
    s = load_scenario(specs_dir() / f"{name}.yaml", overrides)
    alive = []
    enabled = []

    def watch(rec):
        alive.append(weakref.ref(rec))
        enabled.append(gc.isenabled())

    outcome = run(s, [Callback(watch)], max_steps=60)
    assert outcome.steps == len(alive) > 10
    assert all(enabled)  # the loop never switches the collector off
    assert sum(r() is not None for r in alive) == 0  # nothing of the run is kept once it is over


@pytest.mark.parametrize("name, overrides", CASES)
def test_a_step_makes_no_reference_cycle(name, overrides):
    s = load_scenario(specs_dir() / f"{name}.yaml", overrides)
    run(s, [], max_steps=3)  # caches of the first steps (condensed patterns, imports)
    gc.collect()
    gc.disable()
    try:
        steps = run(s, [], max_steps=60).steps
        found = gc.collect()
    finally:
        gc.enable()
    assert steps >= 30 and found < 5, f"{found} objects in cycles after {steps} steps"


def test_the_last_state_is_the_state_after_the_last_step(tmp_path):
    """The log and --json's final end with the state the run ended in (no solve on it): the
    CoM after advancing under the last plan, one control period after the last solved step."""
    s = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml")
    records, status = collect(s)
    out = tmp_path / "run.mcap"
    r = hmt("simulate", "wpg04/walk_forward", "-o", str(out), "--json")
    final = json.loads(r.stdout)["final"]
    assert r.exit_code == 0 and "solver" not in final
    assert final["t"] == pytest.approx(records[-1].t + 0.1) and final["step"] == records[-1].step + 1
    from humoto_cli.families.walking.model import _transition

    last = records[-1]
    m = _transition(0.1, last.program_step.omega, last.preview.intervals[0].T)
    c = m.A @ last.state.cstate + m.B @ last.plan()["cop"][0]  # the test's own advance of the last state
    assert final["com"]["position"][:2] == pytest.approx([c[0], c[3]], abs=1e-15)
    from humoto_cli.view.runs import load_run

    run_ = load_run(out)
    assert run_.steps == len(records) + 1 and run_.states[-1] == final
