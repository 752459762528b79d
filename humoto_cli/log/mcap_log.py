"""Writing an MCAP log atomically: to a hidden temporary file next to the target, renamed
when complete; removed when the run is interrupted or crashes, so that a file at the target
path is always a finished log.  Channels carry JSON messages with a JSON Schema each, or
protobuf messages with their FileDescriptorSet (the Foxglove types); ``log_time`` is the
simulated time in integer nanoseconds.  The file is written by :mod:`.mcap_writer` (the
``mcap`` library's format and records, a cheaper ``add_message``); JSON is encoded by
:func:`json_bytes`.
"""

from __future__ import annotations

import json
import os
import re
from functools import cache
from pathlib import Path

import orjson
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap_protobuf.schema import build_file_descriptor_set

from .._version import __version__
from ..outputs import partial_path
from .mcap_writer import Writer

_ORJSON = orjson.OPT_SERIALIZE_NUMPY
#: bytes the file's writes gather before they go to the system: a few compressed chunks (~43 kB
#: each on a walk) per ``write`` call rather than three calls per chunk
WRITE_BUFFER = 256 * 1024
_NULL = re.compile(b"null").search  # (twice as fast as ``b"null" in data``)


def _plain(value):
    """What ``json.dumps`` cannot write of a message: numpy arrays and scalars as lists and
    numbers, a piece of JSON (``orjson.Fragment``) as its value."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if type(value) is orjson.Fragment:
        return orjson.loads(orjson.dumps(value))
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def json_bytes(message) -> bytes:
    """``message`` as compact JSON, by orjson: what ``json.dumps(message, separators=(",",
    ":"))`` wrote before once decoded (every float in its shortest form that reads back
    exactly, ``1e-05`` written ``0.00001``), ~10x faster on a step's messages, whose numbers
    make most of their cost.  orjson writes NaN and ±inf as ``null``: a message with a
    ``null`` (or with anything orjson does not take: keys that are not strings, integers
    beyond 64 bits) is written by ``json.dumps`` as before (``NaN``, ``Infinity``; ``None`` is
    ``null`` in both).  A message may hold pieces of JSON made once (``orjson.Fragment``: a
    preview's intervals and phases, the same for every step of a horizon), written as they
    are (by ``json.dumps``: their value)."""
    try:
        data = orjson.dumps(message, option=_ORJSON)
    except TypeError:  # orjson.JSONEncodeError: a type or an integer it does not take
        data = b"null"
    if _NULL(data) is not None:
        return json.dumps(message, separators=(",", ":"), default=_plain).encode()
    return data


@cache
def _protobuf_schema(message_type) -> tuple[str, bytes]:
    """The schema of a protobuf channel: the type's name and FileDescriptorSet (as
    ``mcap_protobuf.schema.register_schema`` writes it)."""
    return message_type.DESCRIPTOR.full_name, build_file_descriptor_set(message_type).SerializeToString()


_SCHEMA_BYTES: dict[int, tuple[dict, bytes]] = {}  # id(schema) -> (the schema, kept alive; its JSON)


def _schema_bytes(schema: dict) -> bytes:
    """A channel's JSON Schema as ``json.dumps`` writes it, encoded once per schema dict of
    the process (:func:`humoto_cli.log.messages.channel_schemas` shares one dict per model,
    not to be changed; ~0.1 ms per log otherwise)."""
    made = _SCHEMA_BYTES.get(id(schema))
    if made is None or made[0] is not schema:
        made = _SCHEMA_BYTES[id(schema)] = schema, json.dumps(schema).encode()
    return made[1]


class McapLog:
    def __init__(self, path: str | Path, channels: dict[str, dict], metadata: dict[str, str] | None = None,
                 attachments: dict[str, bytes] | None = None, protobuf_channels: dict[str, type] | None = None) -> None:
        self.path = Path(path)
        self.tmp = partial_path(self.path)
        self._file = open(self.tmp, "wb", buffering=WRITE_BUFFER)
        try:
            self._start(channels, metadata or {}, attachments or {}, protobuf_channels or {})
        except BaseException:  # an error or a signal before the log is under way: no file left
            self.abort()
            raise
        self.count = 0

    def _start(self, channels: dict[str, dict], metadata: dict[str, str], attachments: dict[str, bytes],
               protobuf_channels: dict[str, type]) -> None:
        self._writer = Writer(self._file)
        self._writer.start(profile="", library=f"hmt {__version__}")
        self._channels = {}
        for topic, schema in channels.items():
            sid = self._writer.register_schema(schema.get("title", topic), SchemaEncoding.JSONSchema, _schema_bytes(schema))
            self._channels[topic] = self._writer.register_channel(topic, MessageEncoding.JSON, sid)
        for topic, message_type in protobuf_channels.items():
            name, data = _protobuf_schema(message_type)
            sid = self._writer.register_schema(name, SchemaEncoding.Protobuf, data)
            self._channels[topic] = self._writer.register_channel(topic, MessageEncoding.Protobuf, sid)
        self._writer.add_metadata("hmt", {"version": __version__, **metadata})
        for name, data in attachments.items():
            self._writer.add_attachment(create_time=0, log_time=0, name=name, media_type="application/yaml", data=data)

    def write(self, topic: str, t: float, message: dict) -> None:
        """A JSON message (:func:`json_bytes`)."""
        self.write_data(topic, t, json_bytes(message))

    def write_data(self, topic: str, t: float, data: bytes) -> None:
        """A message already encoded as its channel's encoding says."""
        ns = int(round(t * 1e9))
        self._writer.add_message(self._channels[topic], ns, data, ns, self.count)
        self.count += 1

    def write_all(self, t: float, messages) -> None:
        """Messages ``(topic, data)`` of one time, already encoded, in their order."""
        ns, add, channels, count = int(round(t * 1e9)), self._writer.add_message, self._channels, self.count
        for topic, data in messages:
            add(channels[topic], ns, data, ns, count)
            count += 1
        self.count = count

    def close(self) -> Path:
        """Finish the file and move it into place."""
        self._writer.finish()
        self._file.close()
        os.replace(self.tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Drop the partial file."""
        try:
            self._file.close()
        finally:
            self.tmp.unlink(missing_ok=True)

    def __enter__(self) -> McapLog:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            if not self._file.closed:
                self.close()
        else:
            self.abort()
