"""The log's pieces made once and its file's writes gathered.  The log's walking preview carries the horizon's intervals and phases as JSON made once per
horizon (``orjson.Fragment``, :func:`humoto_cli.families.walking.messages.preview_from`): its
JSON is the preview message's, byte for byte, and decodes to the message hmt wrote before
issue 13 (``tests/log_reference.py``, the independent truth); a message with a piece of JSON
that ``json.dumps`` writes (a NaN among its numbers) gets the piece's value.  The MCAP writer
counts its offsets itself, so that the file can gather its writes."""

import io
import json
import math

import orjson
import pytest
import zstandard
from log_reference import BUILDERS
from mcap.writer import CompressionType
from mcap.writer import Writer as LibraryWriter
from test_log_encoding import _drive, same  # (equal JSON values, every float bit for bit)

from humoto_cli.families import load_scenario
from humoto_cli.families.walking import messages
from humoto_cli.log.mcap_log import WRITE_BUFFER, json_bytes
from humoto_cli.log.mcap_writer import Writer
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import Collect, run


@pytest.mark.parametrize("name", ["wpg04/walk_forward", "wpg04/turn", "wpg03/follower"])
def test_the_log_s_preview_is_the_preview_message_and_the_reference_s(name):
    scenario = load_scenario(specs_dir() / f"{name}.yaml")
    keep = Collect()
    run(scenario, [keep])
    _, reference = BUILDERS["walking"]
    for r in keep.records:
        logged = json_bytes(messages.preview_from(messages.preview_parts(r)))
        assert logged == json_bytes(messages.preview_message(r))
        assert same(json.loads(logged), json.loads(json.dumps(reference(r), separators=(",", ":"))))


def test_a_piece_of_json_is_written_as_its_value_when_json_dumps_writes_the_message():
    pieces = {"intervals": [0.1, 0.25, 1e-05], "phases": ["ds", "lss"], "x": {"a": [1.5, -0.0]}}
    for values in ({"t": math.nan}, {"t": 0.5, "cop": [[math.inf, 1.0]]}):
        plain = {**values, **pieces}
        with_pieces = {**values, **{k: orjson.Fragment(orjson.dumps(v)) for k, v in pieces.items()}}
        assert json_bytes(with_pieces) == json.dumps(plain, separators=(",", ":")).encode() == json_bytes(plain)


@pytest.mark.parametrize("prefix", [b"", b"x" * 13])
def test_the_writer_counts_the_offsets_from_where_its_stream_was_as_the_library_s_tell_does(prefix):
    """The writer counts the bytes it writes instead of asking the stream where it is (the
    log's file gathers its writes in :data:`WRITE_BUFFER`): the library's file, byte for byte,
    after bytes already in the stream, and through a buffered file."""
    a, b = io.BytesIO(prefix), io.BytesIO(prefix)
    a.seek(0, io.SEEK_END)
    b.seek(0, io.SEEK_END)
    _drive(LibraryWriter(a, compression=CompressionType.ZSTD, chunk_size=20_000), 400)
    _drive(Writer(b, compression=("zstd", zstandard.compress), chunk_size=20_000), 400)
    assert a.getvalue() == b.getvalue()


def test_the_log_s_buffered_file_is_the_writer_s_file(tmp_path):
    with open(tmp_path / "a.mcap", "wb", buffering=WRITE_BUFFER) as f:
        _drive(Writer(f), 2000)
    b = io.BytesIO()
    _drive(Writer(b), 2000)
    assert (tmp_path / "a.mcap").read_bytes() == b.getvalue()
