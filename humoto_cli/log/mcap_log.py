"""Writing an MCAP log atomically: to a hidden temporary file next to the target, renamed
when complete; removed when the run is interrupted or crashes, so that a file at the target
path is always a finished log.  Channels carry JSON messages with a JSON Schema each, or
protobuf messages with their FileDescriptorSet (the Foxglove types); ``log_time`` is the
simulated time in integer nanoseconds.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import register_schema

from .._version import __version__
from ..outputs import partial_path


class McapLog:
    def __init__(self, path: str | Path, channels: dict[str, dict], metadata: dict[str, str] | None = None,
                 attachments: dict[str, bytes] | None = None, protobuf_channels: dict[str, type] | None = None) -> None:
        self.path = Path(path)
        self.tmp = partial_path(self.path)
        self._file = open(self.tmp, "wb")
        try:
            self._start(channels, metadata or {}, attachments or {}, protobuf_channels or {})
        except BaseException:  # an error or a signal before the log is under way: no file left
            self.abort()
            raise
        self.count = 0

    def _start(self, channels: dict[str, dict], metadata: dict[str, str], attachments: dict[str, bytes],
               protobuf_channels: dict[str, type]) -> None:
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library=f"hmt {__version__}")
        self._channels = {}
        for topic, schema in channels.items():
            sid = self._writer.register_schema(schema.get("title", topic), SchemaEncoding.JSONSchema,
                                               json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(topic, MessageEncoding.JSON, sid)
        for topic, message_type in protobuf_channels.items():
            sid = register_schema(self._writer, message_type)
            self._channels[topic] = self._writer.register_channel(topic, MessageEncoding.Protobuf, sid)
        self._writer.add_metadata("hmt", {"version": __version__, **metadata})
        for name, data in attachments.items():
            self._writer.add_attachment(create_time=0, log_time=0, name=name, media_type="application/yaml", data=data)

    def write(self, topic: str, t: float, message: dict) -> None:
        ns = int(round(t * 1e9))
        self._writer.add_message(self._channels[topic], log_time=ns, publish_time=ns, sequence=self.count,
                                 data=json.dumps(message, separators=(",", ":")).encode())
        self.count += 1

    def write_protobuf(self, topic: str, t: float, message) -> None:
        ns = int(round(t * 1e9))
        self._writer.add_message(self._channels[topic], log_time=ns, publish_time=ns, sequence=self.count,
                                 data=message.SerializeToString())
        self.count += 1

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
