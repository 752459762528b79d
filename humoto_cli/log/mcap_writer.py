"""An MCAP writer with a cheap ``add_message``: the file the ``mcap`` library's
:class:`mcap.writer.Writer` writes (chunked, indexed, with the summary section), byte for byte
when given the same compression (``tests/test_log_encoding.py``), at a fifth to a tenth of
its cost per message.

The library's writer builds a ``Message`` record object per message, keeps the statistics
per message and writes the record in six small pieces, each a ``struct.pack``, with two
seeks of a ``BytesIO`` (3-8 µs per message as their size grows, four messages per control
step; 0.6-1 µs here).  Here a
message is one ``struct.pack`` of its 31-byte head appended to the chunk being built with
its data, and one ``(log_time, offset)`` pair in its channel's index; the statistics, the
times of a chunk and the message indexes are counted when a chunk is finished, and the chunk
record's head is one ``struct.pack`` before its compressed data (the fields of
``mcap.records.Chunk.write``).  Every other record is written by the library's own record
classes (:mod:`mcap.records`), in the order
its writer writes them (the code of :meth:`finish` follows ``mcap.writer.Writer.finish``,
mcap 1.x, MIT licence).

Two settings differ from the library's writer.  Chunks are compressed with zstd at level 1
(:data:`ZSTD_LEVEL`), ~30 % faster than the library's level 3 on these logs for a file as
small (walk_forward: 0.82 ms and 117 kB against 1.1-1.4 ms and 118 kB), and every zstd frame
carries its content checksum: a damaged chunk always fails to decompress (without it, half of
the damages tried on walk_forward's chunk decompressed into wrong bytes, which only the
chunk's CRC caught, and :mod:`.reader` could keep nothing of the chunk).  And chunks are
finished at :data:`CHUNK_SIZE` = 128 kiB rather than 1 MiB: a damaged chunk costs a reader
(``hmt view``, ``hmt plot``) at most that much of the run, the steps before it are read; the
file is ~2 % larger.
"""

from __future__ import annotations

import struct
import zlib
from typing import IO, Callable

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Attachment, AttachmentIndex, Channel, ChunkIndex, DataEnd, Footer, Header, Metadata,
                          MetadataIndex, Schema, Statistics, SummaryOffset)

MAGIC = b"\x89MCAP0\r\n"
#: zstd level of the chunks (the library's writer: ``zstandard.compress``, level 3)
ZSTD_LEVEL = 1
#: a chunk is finished once larger (the library's writer: 1 MiB)
CHUNK_SIZE = 128 * 1024

_MESSAGE = struct.Struct("<BQHIQQ")  # opcode, record length, channel, sequence, log time, publish time
_MESSAGE_HEAD = _MESSAGE.size  # 31 bytes
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, record length, channel, length of the entries
_CHUNK_HEAD = struct.Struct("<BQQQQI")  # opcode, record length, start and end times, uncompressed size and CRC
_LENGTH = struct.Struct("<Q")


def zstd(level: int = ZSTD_LEVEL) -> tuple[str, Callable[[bytes], bytes]]:
    """The chunks' compression: its name in the file and the function (zstd frames with
    their content checksum)."""
    import zstandard

    return "zstd", zstandard.ZstdCompressor(level=level, write_checksum=True).compress


class Writer:
    """Writes an MCAP file to ``stream`` as ``mcap.writer.Writer(stream, chunk_size)`` does
    (every index, the summary with statistics and summary offsets, record CRCs, no
    data-section CRC), but for the compression of the chunks: ``compression`` is ``(name,
    compress)`` (:func:`zstd` by default; ``("", None)`` for none)."""

    def __init__(self, stream: IO[bytes], compression: tuple[str, Callable[[bytes], bytes] | None] | None = None,
                 chunk_size: int = CHUNK_SIZE) -> None:
        self._stream = stream
        self._offset = stream.tell()  # where the next byte goes (counted here: a tell() may be a system call)
        self._compression, self._compress = compression if compression is not None else zstd()
        name = self._compression.encode()
        self._compression_field = struct.pack("<I", len(name)) + name  # (a prefixed string)
        self._chunk_size = chunk_size
        self._records = RecordBuilder()
        self._schemas: dict[int, bytes] = {}  # id -> the record, serialised (in the first chunk and the summary)
        self._channels: dict[int, bytes] = {}
        self._attachment_indexes: list[AttachmentIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._counts: dict[int, int] = {}  # channel -> messages, in the order of their first message
        self._message_count = self._chunk_count = self._attachment_count = self._metadata_count = 0
        self._start_time = self._end_time = 0
        self._chunk_start()

    # -- the chunk being built -------------------------------------------------------------
    def _chunk_start(self) -> None:
        self._parts: list[bytes] = []
        self._size = 0  # bytes of the chunk so far
        self._index: dict[int, list[int]] = {}  # channel -> [log time, offset, log time, offset ...]

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int, sequence: int = 0) -> None:
        """One message into the chunk being built (finished once larger than the chunk size)."""
        entries = self._index.get(channel_id)
        if entries is None:
            entries = self._index[channel_id] = []
        entries += (log_time, self._size)
        parts = self._parts
        parts.append(_MESSAGE.pack(Opcode.MESSAGE, 22 + len(data), channel_id, sequence, log_time, publish_time))
        parts.append(data)
        self._size += _MESSAGE_HEAD + len(data)
        if self._size > self._chunk_size:
            self._finish_chunk()

    def _finish_chunk(self) -> None:
        if not self._index:
            return
        index = self._index
        times = [t for entries in index.values() for t in entries[::2]]
        start, end = min(times), max(times)
        data = b"".join(self._parts)
        n = len(times)
        if self._message_count == 0:
            self._start_time, self._end_time = start, end
        else:
            self._start_time, self._end_time = min(self._start_time, start), max(self._end_time, end)
        self._message_count += n
        for channel, entries in index.items():
            self._counts[channel] = self._counts.get(channel, 0) + len(entries) // 2
        self._chunk_count += 1
        compressed = self._compress(data) if self._compress is not None else data
        # the Chunk record (mcap.records.Chunk.write's fields), its head packed here and its
        # data written as it is (not copied twice through a RecordBuilder)
        name = self._compression_field
        head = _CHUNK_HEAD.pack(Opcode.CHUNK, _CHUNK_HEAD.size - 9 + len(name) + 8 + len(compressed), start, end, len(data),
                                zlib.crc32(data)) + name + _LENGTH.pack(len(compressed))
        self._flush()
        chunk_start = self._offset
        self._out(head)
        self._out(compressed)
        chunk_length = len(head) + len(compressed)
        index_start = chunk_start + chunk_length
        offsets, pieces, at = {}, [], 0
        for channel, entries in index.items():
            offsets[channel] = index_start + at
            pieces.append(_INDEX_HEAD.pack(Opcode.MESSAGE_INDEX, 6 + 8 * len(entries), channel, 8 * len(entries)))
            pieces.append(struct.pack(f"<{len(entries)}Q", *entries))
            at += _INDEX_HEAD.size + 8 * len(entries)
        self._out(b"".join(pieces))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=start, message_end_time=end, chunk_start_offset=chunk_start, chunk_length=chunk_length,
            message_index_offsets=offsets, message_index_length=at, compression=self._compression,
            compressed_size=len(compressed), uncompressed_size=len(data)))
        self._chunk_start()

    # -- the other records -----------------------------------------------------------------
    def _out(self, data: bytes) -> None:
        self._stream.write(data)
        self._offset += len(data)

    def _flush(self) -> None:
        if self._records.count:
            self._out(self._records.end())

    def start(self, profile: str = "", library: str = "") -> None:
        self._out(MAGIC)
        Header(profile, library).write(self._records)
        self._flush()

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema_id = len(self._schemas) + 1
        self._schemas[schema_id] = self._add_to_chunk(Schema(id=schema_id, data=data, encoding=encoding, name=name))
        return schema_id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int, metadata: dict[str, str] | None = None) -> int:
        channel_id = len(self._channels) + 1
        self._channels[channel_id] = self._add_to_chunk(Channel(id=channel_id, topic=topic, message_encoding=message_encoding,
                                                                schema_id=schema_id, metadata=metadata or {}))
        return channel_id

    def _add_to_chunk(self, record) -> bytes:
        """A schema or channel record goes into the chunk being built, where the library's
        writer puts it (and the summary, as serialised here)."""
        builder = RecordBuilder()
        record.write(builder)
        data = builder.end()
        self._parts.append(data)
        self._size += len(data)
        if self._size > self._chunk_size:
            self._finish_chunk()
        return data

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self._flush()
        offset = self._offset
        self._metadata_count += 1
        Metadata(name=name, metadata=data).write(self._records)
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=self._records.count, name=name))
        self._flush()

    def add_attachment(self, create_time: int, log_time: int, name: str, media_type: str, data: bytes) -> None:
        self._flush()
        offset = self._offset
        self._attachment_count += 1
        attachment = Attachment(create_time=create_time, log_time=log_time, name=name, media_type=media_type, data=data)
        attachment.write(self._records)
        self._attachment_indexes.append(AttachmentIndex(offset=offset, length=self._records.count, create_time=create_time,
                                                        log_time=log_time, data_size=len(data), name=name, media_type=media_type))
        self._flush()

    def finish(self) -> None:
        """The last chunk, the data end, the summary section and the footer (the stream is
        left open)."""
        self._finish_chunk()
        DataEnd(0).write(self._records)
        self._flush()
        summary_start = self._offset
        summary = RecordBuilder()
        offsets = []

        def group(opcode, records) -> None:
            begin = summary.count
            for record in records:
                if type(record) is bytes:  # (serialised already)
                    summary.write(record)
                else:
                    record.write(summary)
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + begin, group_length=summary.count - begin))

        group(Opcode.SCHEMA, self._schemas.values())
        group(Opcode.CHANNEL, self._channels.values())
        group(Opcode.STATISTICS, [Statistics(
            attachment_count=self._attachment_count, channel_count=len(self._channels), channel_message_counts=self._counts,
            chunk_count=self._chunk_count, message_count=self._message_count, metadata_count=self._metadata_count,
            message_start_time=self._start_time, message_end_time=self._end_time, schema_count=len(self._schemas))])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.ATTACHMENT_INDEX, self._attachment_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        summary_offset_start = summary_start + summary.count
        for offset in offsets:
            offset.write(summary)
        data = summary.end()
        crc = zlib.crc32(struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, 0 if not data else summary_start, summary_offset_start),
                         zlib.crc32(data))
        self._out(data)
        Footer(summary_start=0 if not data else summary_start, summary_offset_start=summary_offset_start,
               summary_crc=crc).write(self._records)
        self._flush()
        self._out(MAGIC)
