"""The cheap log (issue 13): the MCAP sink writes what it wrote before, message for message.

On the records of real runs (walking, WPG v.03 with its wrench, a push, no preview, Pepper,
linear systems), the log of :class:`~humoto_cli.sim.run.McapSink` (orjson, the Foxglove
templates, :mod:`humoto_cli.log.mcap_writer`) against ``log_reference.py`` (the code before:
dicts, ``json.dumps``, the scene built with the protobuf classes, the ``mcap`` library's
writer): the same records in the same order, the JSON decoded to the same values (every
float bit for bit), the protobuf decoded to the same messages (re-serialised: the same
bytes).  The writer against the library's, byte for byte; JSON floats read back exactly."""

import io
import json
import math
import random
import struct
import warnings

import numpy as np
import orjson
import pytest
import zstandard
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap.writer import Writer as LibraryWriter
from mcap_protobuf.schema import register_schema

import log_reference
from humoto_cli.draw import foxglove as fg
from humoto_cli.families import load_scenario
from humoto_cli.log.mcap_log import json_bytes
from humoto_cli.log.mcap_writer import CHUNK_SIZE, Writer
from humoto_cli.log.reader import read_log
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import Collect, run
from humoto_cli.sim.run import McapSink

PROTOBUF = {"/tf": FrameTransform, "/scene": SceneUpdate}
SCENARIOS = [("wpg04/walk_forward", []), ("wpg04/turn", []), ("wpg04/push_recovery", []), ("wpg03/follower", []),
             ("wpg04/walk_in_place", ["output.preview=false"]), ("pepper/s_curve", []), ("pepper/rotate_in_place", []),
             ("linear/double_integrator", []), ("linear/quadrotor_hover", []), ("linear/mass_spring", [])]


def same(a, b) -> bool:
    """Equal JSON values, with the same types and every float's bits."""
    if isinstance(a, float) or isinstance(b, float):
        return type(a) is type(b) and struct.pack("<d", a) == struct.pack("<d", b)
    if isinstance(a, dict):
        return type(b) is dict and list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return type(b) is list and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def read(path):
    """(schemas, channels, metadata, attachments, statistics, [(topic, log time, publish time, sequence, data)])."""
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        schemas = {s.id: (s.name, s.encoding, s.data) for s in summary.schemas.values()}
        channels = {c.id: (c.topic, c.message_encoding, c.schema_id) for c in summary.channels.values()}
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        attachments = {a.name: (a.media_type, a.data) for a in reader.iter_attachments()}
        stats = summary.statistics
        messages = [(c.topic, m.log_time, m.publish_time, m.sequence, m.data) for _, c, m in reader.iter_messages(log_time_order=False)]
    return schemas, channels, metadata, attachments, stats, messages


@pytest.fixture(scope="module", params=SCENARIOS, ids=[n if not o else f"{n} {' '.join(o)}" for n, o in SCENARIOS])
def logs(request, tmp_path_factory):
    """A run's records written by the present sink and by the reference."""
    name, overrides = request.param
    scenario = load_scenario(specs_dir() / f"{name}.yaml", overrides)
    keep = Collect()
    outcome = run(scenario, [keep])
    tmp = tmp_path_factory.mktemp(name.replace("/", "_"))
    sink, reference = McapSink(scenario, tmp / "now.mcap"), log_reference.ReferenceLog(scenario, tmp / "before.mcap")
    for r in keep.records:
        sink.step(r)
        reference.step(r)
    sink.finish(keep.last, outcome)
    reference.finish(keep.last, outcome)
    return scenario, read(tmp / "now.mcap"), read(tmp / "before.mcap"), tmp / "now.mcap"


def test_the_log_holds_what_it_held(logs):
    scenario, now, before, _ = logs
    (schemas, channels, metadata, attachments, stats, messages), (schemas0, channels0, metadata0, attachments0, stats0, messages0) = now, before
    assert (schemas, channels, metadata, attachments) == (schemas0, channels0, metadata0, attachments0)
    assert (stats.message_count, stats.channel_message_counts, stats.message_start_time, stats.message_end_time) == \
        (stats0.message_count, stats0.channel_message_counts, stats0.message_start_time, stats0.message_end_time)
    assert [m[:4] for m in messages] == [m[:4] for m in messages0]  # topics, times, sequence numbers, in order
    topics = {m[0] for m in messages}
    assert topics == {"/hmt/state", "/tf", "/scene", "/hmt/run"} | ({"/hmt/preview"} if scenario.preview else set())
    for (topic, *_, data), (*_, data0) in zip(messages, messages0):
        if topic in PROTOBUF:
            decoded = PROTOBUF[topic].FromString(data)
            assert decoded == PROTOBUF[topic].FromString(data0)
            assert decoded.SerializeToString() == data0, topic  # the same doubles, bit for bit
        else:
            assert same(json.loads(data), json.loads(data0)), (topic, data, data0)


def test_the_log_reads_back_with_hmt_s_reader(logs):
    *_, path = logs
    with open(path, "rb") as f, warnings.catch_warnings():
        warnings.simplefilter("error")
        log = read_log(f)
    assert {c.topic for c in log.channels.values()} >= {"/hmt/state", "/tf", "/scene", "/hmt/run"}
    assert len(log.records) == len(logs[1][5])


def test_the_scenes_of_walking_carry_what_they_did():
    """Beyond the reference: entities on real records decode with the fields the viewer reads."""
    scenario = load_scenario(specs_dir() / "wpg03/follower.yaml")
    keep = Collect()
    run(scenario, [keep], max_steps=5)
    fam, r = scenario.family, keep.records[-1]
    state, preview = fam.state_message(r), fam.preview_message(r)
    tf, scene = (t.FromString(b) for t, b in zip((FrameTransform, SceneUpdate), fam.foxglove_encoder(scenario.metadata).encode(state, preview)))
    ids = [e.id for e in scene.entities]
    assert ids == ["foot_left", "foot_right", "com", "cop", "force", "support", "plan_cop", "plan_com", "plan_footsteps"]
    assert all(e.frame_id == "world" and e.timestamp.seconds * 10**9 + e.timestamp.nanos == round(r.t * 1e9) for e in scene.entities)
    assert [tf.translation.x, tf.translation.y, tf.translation.z] == state["com"]["position"] and tf.child_frame_id == "com"


# -- the pieces ---------------------------------------------------------------------------------

def _drive(writer, n: int) -> None:
    writer.start(profile="", library="hmt test")
    c1 = writer.register_channel("/a", "json", writer.register_schema("a", "jsonschema", b'{"type": "object"}'))
    writer.add_metadata("hmt", {"version": "0", "scenario": "x"})
    writer.add_attachment(create_time=0, log_time=0, name="a.yaml", media_type="application/yaml", data=b"a: 1\n")
    c2 = writer.register_channel("/scene", "protobuf", register_schema(writer, SceneUpdate))
    rnd = random.Random(n)
    for k in range(n):
        t = k * 50_000_000
        writer.add_message(c1, log_time=t, publish_time=t, sequence=2 * k, data=json.dumps({"k": k}).encode() * rnd.randint(1, 60))
        writer.add_message(c2, log_time=t, publish_time=t + 1, sequence=2 * k + 1, data=rnd.randbytes(rnd.randint(0, 4000)))
    if n:
        writer.add_message(c1, log_time=3, publish_time=3, sequence=0, data=b"{}")  # out of time order
    writer.finish()


@pytest.mark.parametrize("n, chunk_size", [(0, 1 << 20), (1, 1 << 20), (75, 1 << 20), (2000, 1 << 20), (400, 20_000), (2000, CHUNK_SIZE)])
def test_the_writer_writes_the_library_s_file(n, chunk_size):
    a, b = io.BytesIO(), io.BytesIO()
    _drive(LibraryWriter(a, compression=CompressionType.ZSTD, chunk_size=chunk_size), n)
    _drive(Writer(b, compression=("zstd", zstandard.compress), chunk_size=chunk_size), n)  # the library's compression
    assert a.getvalue() == b.getvalue()


def test_the_writer_s_own_compression_reads_back():
    f = io.BytesIO()
    _drive(Writer(f), 300)
    f.seek(0)
    reader = make_reader(f, validate_crcs=True)
    assert reader.get_summary().statistics.message_count == 601
    assert sum(1 for _ in reader.iter_messages()) == 601


def test_json_floats_read_back_exactly():
    rnd = random.Random(13)
    values = [struct.unpack("<d", struct.pack("<Q", rnd.getrandbits(64)))[0] for _ in range(20000)]
    values = [v for v in values if math.isfinite(v)]
    values += [0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 1e16, 1e-5, 0.1, 1 / 3, 1e23]
    values += [rnd.uniform(-1, 1) * 10.0 ** rnd.randint(-20, 20) for _ in range(20000)]
    data = json_bytes({"v": values, "a": np.array(values[:100]), "s": np.float64(values[0]), "i": np.int64(7)})
    back = json.loads(data)
    assert same(back["v"], values) and same(back["a"], values[:100]) and same(back["s"], values[0]) and back["i"] == 7
    assert same(orjson.loads(data)["v"], values)


@pytest.mark.parametrize("message", [{"x": math.nan}, {"x": [1.0, math.inf]}, {"x": -math.inf, "y": 0.5}, {"x": None, "y": [0.25]},
                                     {"m": "a \"null\" in a string", "u": "ünï"}, {1: 2.0}, {"x": 2**70}])
def test_json_is_json_dumps_where_orjson_differs(message):
    """Non-finite floats stay NaN / Infinity (orjson would write null), keys and big integers
    as json.dumps writes them."""
    assert same(json.loads(json_bytes(message)), json.loads(json.dumps(message, separators=(",", ":"))))
    if any(isinstance(v, float) and not math.isfinite(v) for v in json.loads(json.dumps(message)).values()):
        assert json_bytes(message) == json.dumps(message, separators=(",", ":")).encode()


@pytest.mark.parametrize("t", [0.0, 1e-9, 0.1, 0.3, 1.0, 7.4, 12.345678901, 2.0**31, 1e6 + 0.5, -0.5, -2.0])
def test_timestamps_are_protobuf_s(t):
    assert fg.timestamp_field(t) == SceneEntity(timestamp=fg.stamp(t)).SerializeToString()
    assert fg.timestamp_field(t) == FrameTransform(timestamp=fg.stamp(t)).SerializeToString()


def test_a_template_decodes_to_the_message_of_its_values():
    s = fg.Slots()
    entities = [fg.template_entity("a", lines=[fg.line([s.many(3), s.many(3)], fg.PLAN)]),
                fg.template_entity("b", lines=[fg.line([(s(), s(), 0.5)], fg.COP, loop=True)])]
    template = fg.SceneTemplate(entities, s)
    values = [0.0, -0.0, 1.5, 1e-300, -2.5, 3.0, math.pi, -7.0]
    expected = SceneUpdate(entities=[fg.entity(2.5, "a", lines=[fg.line([values[:3], values[3:6]], fg.PLAN)]),
                                     fg.entity(2.5, "b", lines=[fg.line([(*values[6:], 0.5)], fg.COP, loop=True)])])
    decoded = SceneUpdate.FromString(template.encode(2.5, values))
    assert decoded == expected and decoded.SerializeToString() == expected.SerializeToString()
    with pytest.raises(ValueError):
        template.encode(2.5, values[:-1])


def test_a_sentinel_that_is_not_serialised_is_an_error():
    s = fg.Slots()
    s()  # handed out, never put in the message
    with pytest.raises(ValueError, match="sentinel 0 is missing"):
        fg.TransformTemplate(FrameTransform(translation=Vector3(x=1.0)), s)


def test_a_damage_anywhere_reads_a_prefix_of_the_run_or_fails_in_words(tmp_path):
    """16 bytes flipped at random places of walk_forward's log (every zstd frame has its
    checksum, chunks are 128 kiB): the run opens with the states before the damage, exactly,
    or not at all with a message in words (e.g. the first chunk, which holds the channels)."""
    from humoto_cli.sim.run import simulate
    from humoto_cli.view.runs import LogError, load_run

    path = tmp_path / "run.mcap"
    simulate(load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml"), output=path)
    data, full = path.read_bytes(), load_run(path)
    bad, rng, opened = tmp_path / "bad.mcap", random.Random(13), 0
    for at in sorted(rng.sample(range(100, len(data) - 100), 40)):
        bad.write_bytes(data[:at] + bytes(b ^ 0xFF for b in data[at:at + 16]) + data[at + 16:])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                run_ = load_run(bad)
            except LogError as exc:
                assert "Traceback" not in str(exc)
                continue
        opened += 1
        assert run_.states == full.states[:run_.steps], at
    assert opened >= 20
