"""Reading an MCAP log record by record, as far as it is whole.

The log is read front to back with the mcap library's stream reader (not through its
summary section, which a cut-off file lacks).  Reading stops cleanly at the first record
that is incomplete or damaged: what came before is kept, the messages of a chunk that is cut
off included (its compressed data is decoded as far as it goes), or damaged where the
decompressor stops at the damage (hmt's writer gives every zstd frame its content checksum:
a damage never decodes into wrong bytes unnoticed), and a :class:`TruncatedLog` warning says
where the file was cut.  A file that is not an MCAP log at all raises
:class:`UnreadableLog` with a message in words.
"""

from __future__ import annotations

import io
import os
import struct
import warnings
from dataclasses import dataclass, field
from typing import BinaryIO, Iterator

from mcap.exceptions import McapError, RecordLengthLimitExceeded
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import MAGIC_SIZE, CRCValidationError, StreamReader, breakup_chunk

MAGIC = b"\x89MCAP0\r\n"
_CHUNK_HEAD = struct.Struct("<BQQQQII")  # opcode, length, start, end, uncompressed size, crc, compression length


class UnreadableLog(ValueError):
    """Not an MCAP log, or damaged before its first record."""


class TruncatedLog(UserWarning):
    """A log that ends (or is damaged) before its end: read up to there."""


class _Cut(Exception):
    """The file ends inside a record."""


class _Whole:
    """A binary file whose reads return all the bytes asked for, or raise :class:`_Cut`."""

    def __init__(self, f) -> None:
        self._f = f
        self.offset = 0

    def read(self, n: int = -1) -> bytes:
        data = self._f.read(n)
        self.offset += len(data)
        if n >= 0 and len(data) < n:
            raise _Cut
        return data


@dataclass
class Log:
    """The records of a log that were read whole, in file order."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    records: list[tuple[Channel, Message]] = field(default_factory=list)

    def schema_names(self) -> dict[str, str]:
        """Topic -> the name of its channel's schema."""
        return {c.topic: self.schemas[c.schema_id].name for c in self.channels.values() if c.schema_id in self.schemas}

    def messages(self, topics: list[str]) -> Iterator[tuple[Channel, Message]]:
        """The messages on ``topics``, in file order."""
        return ((c, m) for c, m in self.records if c.topic in topics)

    def add(self, record) -> None:
        if isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Channel):
            self.channels[record.id] = record
        elif isinstance(record, Metadata):
            self.metadata[record.name] = dict(record.metadata)
        elif isinstance(record, Message) and record.channel_id in self.channels:
            self.records.append((self.channels[record.channel_id], record))


def read_log(f: BinaryIO) -> Log:
    """The records of the log open in ``f`` (a binary file, at its start) up to its end or
    its first incomplete or damaged record (then with a :class:`TruncatedLog` warning naming
    ``f.name``).  Raises :class:`UnreadableLog`."""
    path = getattr(f, "name", "the log")
    size = os.fstat(f.fileno()).st_size
    if size == 0:
        raise UnreadableLog("the file is empty")
    log = Log()
    head = f.read(MAGIC_SIZE)
    if head != MAGIC:
        if MAGIC.startswith(head):
            raise UnreadableLog(f"the file ends at byte {len(head)}, inside the MCAP magic bytes it begins with")
        raise UnreadableLog("not an MCAP file (it does not begin with the MCAP magic bytes)")
    f.seek(0)
    source = _Whole(f)
    records = StreamReader(source, emit_chunks=True, validate_crcs=True, record_size_limit=size).records
    start, header, data_end, damage = MAGIC_SIZE, False, False, None
    while True:
        try:
            record = next(records)
        except (_Cut, RecordLengthLimitExceeded):  # (a record longer than the file: cut off too)
            f.seek(start)
            for inner in _cut_chunk(f.read()):
                log.add(inner)
            break
        except (McapError, ValueError, struct.error) as exc:
            damage = _damage(exc)
            break
        if isinstance(record, Chunk):
            try:
                inner_records = breakup_chunk(record, validate_crc=True)
            except Exception as exc:  # noqa: BLE001  (a decompressor's own error types)
                damage = _damage(exc)
                # what decodes before the damage is whole, unless the whole chunk decoded into
                # wrong bytes (its CRC, or its zstd frame's content checksum, does not match):
                # then nothing of it is kept
                if not isinstance(exc, CRCValidationError) and "checksum" not in str(exc).lower():
                    f.seek(start)
                    for inner in _cut_chunk(f.read(source.offset - start)):
                        log.add(inner)
                break
            for inner in inner_records:
                log.add(inner)
        elif isinstance(record, Footer):
            if f.read() == MAGIC:
                return log
            start = size  # only the closing magic bytes are missing
            break
        header = header or isinstance(record, Header)
        data_end = data_end or isinstance(record, DataEnd)
        log.add(record)
        start = source.offset
    if damage:
        where = f"the log is damaged at byte {start} ({damage})"
    elif start < size:
        where = f"the log is cut off at byte {size} (inside the record that starts at byte {start})"
    else:
        where = f"the log is cut off at byte {size}"
    if not header:
        raise UnreadableLog(f"not a readable MCAP log: {where}, before its header record")
    if data_end:
        warnings.warn(TruncatedLog(f"{path}: {where}, after all its messages"), stacklevel=2)
    else:
        last = f"read up to t = {log.records[-1][1].log_time / 1e9:g} s" if log.records else "no message read"
        warnings.warn(TruncatedLog(f"{path}: {where}: {last}"), stacklevel=2)
    return log


def _damage(exc: Exception) -> str:
    """What is wrong with a record that was read whole, in words."""
    if isinstance(exc, CRCValidationError):
        return "a damaged record: its checksum does not match its content"
    return "a damaged record: its content does not decode"


def _cut_chunk(data: bytes) -> list:
    """The whole records at the start of a chunk record cut off at the end of ``data``
    (nothing when ``data`` is another record or too short to tell)."""
    if len(data) < _CHUNK_HEAD.size or data[0] != Opcode.CHUNK:
        return []
    *_, compression_length = _CHUNK_HEAD.unpack_from(data)
    at = _CHUNK_HEAD.size + compression_length + 8  # the compression's name, the data's length
    if len(data) < at:
        return []
    compression = data[_CHUNK_HEAD.size:at - 8].decode("utf-8", "replace")
    content = _decompress_prefix(compression, data[at:])
    out = []
    try:
        for record in StreamReader(_Whole(io.BytesIO(content)), skip_magic=True, record_size_limit=len(content)).records:
            out.append(record)
    except (_Cut, McapError, ValueError, struct.error):
        pass
    return out


def _decompress_prefix(compression: str, data: bytes, piece: int = 4096) -> bytes:
    """As much of the uncompressed content as the compressed ``data`` of a chunk gives
    before it ends or is damaged (fed in pieces: what came before a damaged one is kept)."""
    if compression == "zstd":
        import zstandard

        decompressor = zstandard.ZstdDecompressor().decompressobj()
    elif compression == "lz4":
        import lz4.frame

        decompressor = lz4.frame.LZ4FrameDecompressor()
    else:
        return data
    out = []
    try:
        for i in range(0, len(data), piece):
            out.append(decompressor.decompress(data[i:i + piece]))
    except Exception:  # noqa: BLE001  (a decompressor's own error types: the damage starts here)
        pass
    return b"".join(out)
