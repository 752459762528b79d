"""``hmt simulate``: the MCAP log read back with the mcap library, the JSON summary, a failed
solve mid-way (exit 3, complete log marked), an interrupted run (no file left)."""

import json

import jsonschema
import numpy as np
import pytest
from mcap.reader import make_reader

from cli_helpers import hmt
from humoto_cli.core.hierarchy import Status
from humoto_cli.paths import specs_dir
from humoto_cli.sim.run import simulate
from humoto_cli.families import load_scenario
from walking_helpers import run


def read(path):
    with open(path, "rb") as f:
        r = make_reader(f, validate_crcs=True)
        summary = r.get_summary()
        schemas = {ch.topic: json.loads(summary.schemas[ch.schema_id].data) for ch in summary.channels.values()
                   if ch.message_encoding == "json"}  # (the Foxglove channels are protobuf: test_view.py)
        messages = {}
        for _, ch, msg in r.iter_messages(topics=["/hmt/state", "/hmt/preview", "/hmt/run"]):  # the JSON channels
            messages.setdefault(ch.topic, []).append((msg.log_time, json.loads(msg.data)))
        meta = {m.name: m.metadata for m in r.iter_metadata()}
        attachments = {a.name: a.data for a in r.iter_attachments()}
    return schemas, messages, meta, attachments


def test_walk_forward_log(tmp_path):
    out = tmp_path / "run.mcap"
    r = hmt("simulate", "wpg04/walk_forward", "-o", str(out), "--json")
    assert r.exit_code == 0, r.stderr
    summary = json.loads(r.stdout)
    schemas, messages, meta, attachments = read(out)
    states = messages["/hmt/state"]
    # one state per control step, and the state after the last one (no solve on it)
    assert summary["status"] == "optimal" and summary["steps"] == len(states) - 1 == 74
    assert summary["final"] == states[-1][1] and "solver" not in states[-1][1] and all("solver" in m for _, m in states[:-1])
    assert set(summary["timing"]) == {"step_median_s", "step_max_s", "solve_median_s"}
    assert 0 < summary["timing"]["solve_median_s"] <= summary["timing"]["step_median_s"] <= summary["timing"]["step_max_s"]
    for topic, msgs in messages.items():
        validator = jsonschema.Draft202012Validator(schemas[topic])
        for _, m in msgs:
            validator.validate(m)
    # log times are the simulated times in nanoseconds, one state and one preview per step
    assert [t for t, _ in states] == [round(m["t"] * 1e9) for _, m in states]
    assert [m["t"] for _, m in states] == pytest.approx(np.arange(75) * 0.1)
    assert len(messages["/hmt/preview"]) == 74 and len(messages["/hmt/preview"][0][1]["cop"]) == 16
    assert messages["/hmt/run"][-1][1]["status"] == "optimal"
    assert meta["hmt"]["scenario"] == "walk_forward" and meta["hmt"]["backend"] == "daqp"
    assert set(attachments) == {"scenario.yaml", "controller.yaml", "robot.yaml"}
    # the logged values are the simulation's
    _, _, records, _ = run("walk_forward")
    for (_, m), rec in zip(states, records):
        assert m["com"]["position"][:2] == pytest.approx(rec.state.cstate[[0, 3]], abs=0)
        assert m["solver"]["status"] == "optimal" and len(m["solver"]["objectives"]) == 2
    phases = [m["support"]["phase"] for _, m in states]
    assert phases[:4] == ["ds", "ds", "ds", "tds"] and phases[-1] == "ds" and "lss" in phases and "rss" in phases
    swinging = [m for _, m in states if "swing" in m]
    assert len(swinging) == 49 and {m["swing"]["foot"] for m in swinging} == {"left", "right"}
    assert not list(tmp_path.glob(".*partial"))


def test_summary_without_a_log_and_the_text_output():
    r = hmt("simulate", "wpg04/walk_in_place")
    assert r.exit_code == 0 and "walk_in_place: optimal, 74 steps" in r.stdout


def test_a_duration_stops_the_run_early():
    r = hmt("simulate", "wpg04/walk_forward", "--set", "duration=1.0", "--json")
    assert r.exit_code == 0 and json.loads(r.stdout)["steps"] == 10


def test_a_failed_solve_mid_way_keeps_the_log_and_exits_3(tmp_path, monkeypatch):
    from humoto_cli.solvers import Solver

    original = Solver.solve
    calls = {"n": 0}

    def failing(self, hierarchy, **kw):
        sol = original(self, hierarchy, **kw)
        calls["n"] += 1
        if calls["n"] == 21:
            sol.status, sol.message = Status.FAILED, "injected failure"
        return sol

    monkeypatch.setattr(Solver, "solve", failing)
    out = tmp_path / "failed.mcap"
    r = hmt("simulate", "wpg04/walk_forward", "-o", str(out), "--json")
    assert r.exit_code == 3
    summary = json.loads(r.stdout)
    assert summary["status"] == "failed" and summary["steps"] == 21 and "injected failure" in r.stderr
    _, messages, _, _ = read(out)
    assert len(messages["/hmt/state"]) == 21 and messages["/hmt/state"][-1][1]["solver"]["status"] == "failed"
    assert messages["/hmt/run"][-1][1]["status"] == "failed" and "injected failure" in messages["/hmt/run"][-1][1]["message"]


def test_an_interrupted_run_leaves_no_file(tmp_path):
    s = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml")
    out = tmp_path / "run.mcap"

    def interrupt(rec):
        if rec.step == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        simulate(s, out, on_step=interrupt)
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_through_the_cli_exits_130_without_a_file(tmp_path, monkeypatch):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    from humoto_cli.families.walking.compile import WalkingScenario

    monkeypatch.setattr(WalkingScenario, "model", interrupted)
    r = hmt("simulate", "wpg04/walk_forward", "-o", str(tmp_path / "run.mcap"))
    assert r.exit_code == 130 and list(tmp_path.iterdir()) == []


def test_an_unwritable_output_is_a_clear_error(tmp_path):
    r = hmt("simulate", "wpg04/walk_forward", "-o", str(tmp_path / "missing" / "run.mcap"))
    assert r.exit_code == 1 and "cannot write" in r.stderr and "Traceback" not in r.stderr


def test_unknown_scenario():
    r = hmt("simulate", "wpg04/nowhere")
    assert r.exit_code == 1 and "no such file or shipped scenario" in r.stderr


def test_non_finite_data_stops_the_run_with_exit_3(tmp_path, monkeypatch):
    from humoto_cli.families.walking.model import WalkingModel, WalkingState

    advance = WalkingModel.advance

    def diverging(self, record):
        advance(self, record)
        if self.k == 12:  # the model blows up after step 11
            st = self.state
            self.state = WalkingState(st.cstate * np.inf, st.com_height, st.feet, st.stance, st.next_stance)

    monkeypatch.setattr(WalkingModel, "advance", diverging)
    out = tmp_path / "run.mcap"
    r = hmt("simulate", "wpg04/walk_forward", "-o", str(out), "--json")
    assert r.exit_code == 3 and "step 12 (t = 1.2 s): the CoM state is not finite" in r.stderr
    assert json.loads(r.stdout)["steps"] == 12
    _, messages, _, _ = read(out)
    assert len(messages["/hmt/state"]) == 12 and messages["/hmt/run"][-1][1]["status"] == "failed"


def test_a_gain_that_overflows_is_reported_at_the_task():
    r = hmt("simulate", "wpg04/walk_forward", "--set", "controller.tasks.com_velocity.gain=1e308")
    assert r.exit_code == 1 and "tasks.com_velocity: task 'com_velocity': A has non-finite entries" in r.stderr
    assert "Warning" not in r.stderr
