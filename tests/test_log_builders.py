"""The MCAP sink's messages are the families' message builders' (issue 13): the log takes a
step's messages as parts and encodes them with its batch (orjson, preview fragments, Foxglove
templates); read back, every ``/hmt/state`` and ``/hmt/preview`` message equals what
``Family.state_message`` / ``preview_message`` build for the same record (every float bit for
bit, keys in order), and every ``/tf`` and ``/scene`` message is ``Family.foxglove_scene`` of
those messages, serialised by protobuf itself (the same bytes)."""

import json

import pytest
from mcap.reader import make_reader

from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import Collect, run
from humoto_cli.sim.run import McapSink
from test_log_encoding import PROTOBUF, same

SCENARIOS = ["wpg04/walk_forward", "wpg04/turn", "wpg04/push_recovery", "wpg03/follower", "pepper/s_curve", "linear/double_integrator"]


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_log_s_messages_are_the_builders(name, tmp_path):
    scenario = load_scenario(specs_dir() / f"{name}.yaml")
    keep = Collect()
    outcome = run(scenario, [keep])
    sink = McapSink(scenario, tmp_path / "log.mcap")
    for r in keep.records:
        sink.step(r)
    sink.finish(keep.last, outcome)
    fam = scenario.family
    expected = []  # (topic, bytes or a decoded JSON value), in the order the sink writes them
    steps = [(r, scenario.preview) for r in keep.records] + ([(keep.last, False)] if keep.last is not None else [])
    for r, with_preview in steps:
        state = fam.state_message(r)
        preview = fam.preview_message(r) if with_preview else None
        tf, scene = fam.foxglove_scene(state, preview, scenario.metadata)
        expected += [("/hmt/state", state), ("/tf", tf.SerializeToString()), ("/scene", scene.SerializeToString())]
        if preview is not None:
            expected.append(("/hmt/preview", preview))
    with open(tmp_path / "log.mcap", "rb") as f:
        written = [(c.topic, m.data) for _, c, m in make_reader(f, validate_crcs=True).iter_messages(log_time_order=False)]
    assert written[-1][0] == "/hmt/run" and len(written) == len(expected) + 1
    for (topic, data), (topic0, message) in zip(written, expected):
        assert topic == topic0
        if type(message) is bytes:  # (the templates write a double that is 0.0: the same message once decoded)
            assert PROTOBUF[topic].FromString(data).SerializeToString() == message, topic
        else:
            assert same(json.loads(data), json.loads(json.dumps(message))), (topic, data)


def _objects(value):
    """``value`` and what its tuples, lists and dicts hold, recursively (not into other objects)."""
    yield value
    if type(value) in (tuple, list):
        for v in value:
            yield from _objects(v)
    elif type(value) is dict:
        for v in value.values():
            yield from _objects(v)


@pytest.mark.parametrize("name", ["wpg04/walk_forward", "pepper/s_curve", "linear/double_integrator"])
def test_the_log_s_pending_steps_hold_no_solution(name, tmp_path):
    """The steps the log's batch holds keep their solve's fields, not the solution (its
    hierarchy's rows), and write what the solution's ``solver`` part is."""
    from humoto_cli.core.hierarchy import Solution
    from humoto_cli.log.messages import solver_info

    scenario = load_scenario(specs_dir() / f"{name}.yaml")
    keep = Collect()
    run(scenario, [keep], max_steps=5)
    sink = McapSink(scenario, tmp_path / "log.mcap")
    for r in keep.records:
        sink.step(r)
    assert len(sink._pending) == len(keep.records)
    assert not any(isinstance(x, Solution) for step in sink._pending for x in _objects(step))
    for r, (_, parts, _) in zip(keep.records, sink._pending):
        assert same(sink._state_from(parts)["solver"], solver_info(r.solution))
    sink.abort()


def test_varints_are_protobuf_s():
    """The Foxglove templates' varints (timestamps, lengths) against protobuf's encoder, at
    every byte count's edges and on random numbers up to 2**64."""
    import random

    from google.protobuf.internal.encoder import _VarintBytes

    from humoto_cli.draw.foxglove import _varint

    rng = random.Random(13)
    numbers = {0, 1, 10**9 - 1, 10**9, 2**64 - 1} | {2**b + d for b in range(1, 64) for d in (-1, 0, 1)}
    numbers |= {rng.randrange(2**b) for b in (8, 14, 21, 28, 30, 35, 36, 64) for _ in range(200)}
    for n in sorted(numbers):
        assert _varint(n) == _VarintBytes(n), n
