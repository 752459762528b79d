"""The log's walking preview carries the horizon's intervals and phases as JSON made once per
horizon (``orjson.Fragment``, :func:`humoto_cli.families.walking.messages.preview_from`): its
JSON is the preview message's, byte for byte, and decodes to the message hmt wrote before
issue 13 (``tests/log_reference.py``, the independent truth); a message with a piece of JSON
that ``json.dumps`` writes (a NaN among its numbers) gets the piece's value."""

import json
import math

import orjson
import pytest
from log_reference import BUILDERS
from test_log_encoding import same  # (equal JSON values, every float bit for bit)

from humoto_cli.families import load_scenario
from humoto_cli.families.walking import messages
from humoto_cli.log.mcap_log import json_bytes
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
