"""The log makes a step's messages after the step (with its batch, from the parts taken at the
step: :meth:`Family.message_parts`): in closed loop, the ``/hmt/state`` and
``/hmt/preview`` messages of the MCAP log are the ones the family's builders make at the step
itself, bit for bit (the independent truth: a sink that builds them as the step ends, before
any later step can change what the record holds)."""

import json
from types import SimpleNamespace

import pytest
from mcap.reader import make_reader
from test_log_encoding import same  # (equal JSON values, every float bit for bit)

from humoto_cli.families import load_scenario
from humoto_cli.log.mcap_log import json_bytes
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import run
from humoto_cli.sim.run import McapSink

SCENARIOS = [("wpg04/walk_forward", []), ("wpg04/turn", []), ("wpg04/push_recovery", []), ("wpg03/follower", []),
             ("wpg04/walk_in_place", ["output.preview=false"]), ("pepper/s_curve", []), ("pepper/rotate_in_place", []),
             ("linear/double_integrator", [])]


class AtTheStep:
    """The messages as each step ends (JSON, decoded)."""

    def __init__(self, scenario) -> None:
        self.family, self.preview = scenario.family, scenario.preview
        self.states, self.previews = [], []

    def step(self, record) -> None:
        self.states.append(json.loads(json_bytes(self.family.state_message(record))))
        if self.preview:
            self.previews.append(json.loads(json_bytes(self.family.preview_message(record))))

    def finish(self, last, outcome) -> None:
        if last is not None:
            self.states.append(json.loads(json_bytes(self.family.state_message(last))))


def logged_messages(path) -> dict[str, list]:
    """The ``/hmt/state`` and ``/hmt/preview`` messages of an MCAP log (JSON, decoded)."""
    logged = {"/hmt/state": [], "/hmt/preview": []}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=False):
            if channel.topic in logged:
                logged[channel.topic].append(json.loads(message.data))
    return logged


@pytest.mark.parametrize("name, overrides", SCENARIOS, ids=[n if not o else f"{n} {' '.join(o)}" for n, o in SCENARIOS])
def test_the_log_holds_the_messages_of_the_steps_themselves(name, overrides, tmp_path):
    scenario = load_scenario(specs_dir() / f"{name}.yaml", overrides)
    truth = AtTheStep(scenario)
    run(scenario, [truth, McapSink(scenario, tmp_path / "run.mcap")])
    logged = logged_messages(tmp_path / "run.mcap")
    assert len(logged["/hmt/state"]) == len(truth.states) > 10
    assert len(logged["/hmt/preview"]) == len(truth.previews) == (len(truth.states) - 1 if scenario.preview else 0)
    assert all(same(a, b) for a, b in zip(logged["/hmt/state"], truth.states))
    assert all(same(a, b) for a, b in zip(logged["/hmt/preview"], truth.previews))


def test_a_family_without_message_parts_logs_the_messages_taken_whole_at_the_step(tmp_path, monkeypatch):
    """A family whose messages module has the builders alone (``state_message``,
    ``preview_message``: no ``state_parts``; :meth:`Family.message_parts`) has its messages
    taken whole at the step and logged as they are: the same messages as the builders'."""
    scenario = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml")
    family, real = scenario.family, scenario.family.module
    messages = real("messages")
    whole = SimpleNamespace(CHANNELS=messages.CHANNELS, state_message=messages.state_message,
                            preview_message=messages.preview_message)
    monkeypatch.setattr(family, "module", lambda name: whole if name == "messages" else real(name))
    state_parts, state_from, preview_parts, preview_from = family.message_parts()
    assert state_from is preview_from and state_from is not messages.state_from  # (the messages as they are)
    truth = AtTheStep(scenario)
    run(scenario, [truth, McapSink(scenario, tmp_path / "run.mcap")])
    logged = logged_messages(tmp_path / "run.mcap")
    assert len(logged["/hmt/state"]) == len(truth.states) > 10 and len(logged["/hmt/preview"]) == len(truth.previews) > 10
    assert all(same(a, b) for a, b in zip(logged["/hmt/state"], truth.states))
    assert all(same(a, b) for a, b in zip(logged["/hmt/preview"], truth.previews))
