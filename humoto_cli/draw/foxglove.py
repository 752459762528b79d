"""Foxglove-typed channels of a run, so that the same MCAP opens in Foxglove (or Lichtblick)
with a 3D view: ``/tf`` (``foxglove.FrameTransform``) and ``/scene`` (``foxglove.SceneUpdate``),
protobuf-encoded with the official schemas (``foxglove-schemas-protobuf``).  Each family builds
its scene from the ``/hmt/state`` and ``/hmt/preview`` messages of the step with the
primitives below (world frame, metres, radians; z up).
"""

from __future__ import annotations

import math
import operator
import struct

from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp

from . import geometry

CHANNELS = {"/tf": FrameTransform, "/scene": SceneUpdate}
WORLD = "world"
#: RGBA colours shared by the families' scenes
MASS, COM, COP, PLAN, SUPPORT, BODY = ((0.25, 0.45, 1.0, 0.8), (0.9, 0.1, 0.1, 1.0), (0.1, 0.7, 0.2, 1.0),
                                       (0.9, 0.6, 0.1, 0.8), (0.1, 0.7, 0.2, 0.6), (0.6, 0.3, 0.9, 1.0))


def yaw_quaternion(yaw: float) -> Quaternion:
    """The rotation by ``yaw`` about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def stamp(t: float) -> Timestamp:
    ns = int(round(t * 1e9))
    return Timestamp(seconds=ns // 10**9, nanos=ns % 10**9)


def pose(x: float, y: float, z: float, yaw: float = 0.0) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=yaw_quaternion(yaw))


def color(c) -> Color:
    return Color(r=c[0], g=c[1], b=c[2], a=c[3])


def line(points, rgba, loop: bool = False, thickness: float = 3.0) -> LinePrimitive:
    return LinePrimitive(type=LinePrimitive.LINE_LOOP if loop else LinePrimitive.LINE_STRIP, pose=pose(0, 0, 0),
                         thickness=thickness, scale_invariant=True, color=color(rgba),
                         points=[Point3(x=p[0], y=p[1], z=p[2] if len(p) > 2 else 0.0) for p in points])


def entity(t: float, name: str, **primitives) -> SceneEntity:
    return SceneEntity(timestamp=stamp(t), frame_id=WORLD, id=name, **primitives)


def rectangle(center, yaw: float, lower, upper) -> list[tuple[float, float, float]]:
    """The corners of the box ``lower <= local <= upper`` of a frame at ``center``, ``yaw``,
    just above the ground."""
    return [(float(x), float(y), 0.001) for x, y in geometry.rectangle(center, yaw, lower, upper)]


def rectangle_xy(center, yaw: float, lower, upper) -> list[float]:
    """The x, y of :func:`rectangle`'s corners, flat, the very doubles.  At ``yaw == 0`` the
    rotation's products are exact (by 1 and ±0), so the product by BLAS gives ``local`` itself
    and the corners are ``center + local``, written here without numpy; but for the sign of a
    zero product, which the sum with the centre erases unless both are zero (those, and
    bounds not finite, whose product by 0 is NaN, go the way of :func:`rectangle`)."""
    if yaw == 0.0:
        x, y = center[0], center[1]
        (l0, l1), (u0, u1) = lower, upper
        if -math.inf < l0 + l1 + u0 + u1 < math.inf and (x or (l0 and u0)) and (y or (l1 and u1)):
            return [x + l0, y + l1, x + u0, y + l1, x + u0, y + u1, x + l0, y + u1]
    return geometry.rectangle(center, yaw, lower, upper).ravel().tolist()


# -- serialised scenes from templates ----------------------------------------------------------
#
# Building a SceneUpdate from the protobuf classes costs ~130 µs a step (a hundred small
# messages made and filled one field at a time).  A family's scene has the same structure step
# after step (the same entities, colours, sizes, frame ids; a plan of the same length): it is
# built once with the protobuf classes, a *sentinel* in every double that changes, and
# serialised; a double is a fixed 8-byte field, so a step writes its numbers in place of the
# sentinels' bytes and the step's timestamp field at the head of every entity, in one
# struct.pack (a format per length of the timestamp field).  The
# bytes decode to the message the classes would build from the same numbers (a double that is
# 0.0 is written rather than left out: the same message once decoded), which
# ``tests/test_log_encoding.py`` checks on whole runs against the families' scene builders.

_SENTINEL = 0x0123_4567_89AB_0000  # the bits of the first sentinel: a tiny normal double (~3.5e-303)


class Slots:
    """Hands out the sentinels of a template's changing doubles, in the order the step's
    values will come in."""

    def __init__(self) -> None:
        self.marks: list[bytes] = []

    def __call__(self) -> float:
        mark = struct.pack("<Q", _SENTINEL + len(self.marks))
        self.marks.append(mark)
        return struct.unpack("<d", mark)[0]

    def many(self, n: int) -> list[float]:
        return [self() for _ in range(n)]


def _varint(n: int) -> bytes:
    """A protobuf varint of ``n >= 0``: 7 bits a byte, the least significant first, the high
    bit set on every byte but the last.  Below 2**35 (a timestamp's nanoseconds; its seconds
    for a thousand years) the bytes are one integer's, its 7-bit groups spread to 8 bits each
    (``int.to_bytes``: ~3x faster than a loop per byte on the nanoseconds' 5 bytes)."""
    if n < 0x80:
        return _ONE_BYTE[n]
    if n < 1 << 35:
        k = (n.bit_length() + 6) // 7
        spread = n & 0x7F | (n & 0x3F80) << 1 | (n & 0x1FC000) << 2 | (n & 0xFE00000) << 3 | (n & 0x7F0000000) << 4
        return (spread | _CONTINUED[k]).to_bytes(k, "little")
    out = bytearray()
    while n > 0x7F:
        out.append(n & 0x7F | 0x80)
        n >>= 7
    out.append(n)
    return bytes(out)


_ONE_BYTE = [bytes((n,)) for n in range(0x80)]
_CONTINUED = [sum(0x80 << 8 * i for i in range(k - 1)) for k in range(6)]  # the high bits of a k-byte varint's first k - 1 bytes


def _tag(message_type, name: str) -> bytes:
    """The tag of a length-delimited field (a message or a string)."""
    return _varint(message_type.DESCRIPTOR.fields_by_name[name].number << 3 | 2)


_TIMESTAMP_TAG = _tag(SceneEntity, "timestamp")
assert _TIMESTAMP_TAG == _tag(FrameTransform, "timestamp")
_ENTITIES_TAG = _tag(SceneUpdate, "entities")
_last_stamp: tuple[float, bytes] = (math.nan, b"")


def timestamp_field(t: float) -> bytes:
    """The ``timestamp`` field (number 1 of SceneEntity and FrameTransform) of :func:`stamp`'s
    Timestamp, serialised (the last one kept: the transform and the scene of a step share it)."""
    global _last_stamp
    if _last_stamp[0] == t:
        return _last_stamp[1]
    seconds, nanos = divmod(int(round(t * 1e9)), 10**9)
    if seconds < 0:  # (a negative int64 is ten bytes: as protobuf writes it)
        data = stamp(t).SerializeToString()
    else:  # google.protobuf.Timestamp: seconds (1) and nanos (2), varints, left out when 0
        data = (b"\x08" + _varint(seconds) if seconds else b"") + (b"\x10" + _varint(nanos) if nanos else b"")
    field = _TIMESTAMP_TAG + _varint(len(data)) + data
    _last_stamp = (t, field)
    return field


class _Patched:
    """A serialised message whose sentinels a step replaces by its values and whose *holes*
    (``hole`` bytes at each offset of ``holes``) take the step's timestamp field: one
    ``struct`` format, whose fixed arguments are the bytes between them."""

    def __init__(self, data: bytes, slots: Slots, holes: list[int] = (), hole: int = 0) -> None:
        at = []
        for k, mark in enumerate(slots.marks):
            i = data.find(mark)
            if i < 0 or data.find(mark, i + 1) >= 0:
                raise ValueError(f"the template's sentinel {k} is {'missing' if i < 0 else 'ambiguous'} in its serialisation")
            at.append(i)
        order = sorted(range(len(at)), key=at.__getitem__)
        # the values in the order of their bytes (the order they were handed out in, unless
        # the serialisation puts fields in another)
        self._reorder = None if order == list(range(len(at))) else operator.itemgetter(*order)
        events = sorted([(i, 8, "d") for i in at] + [(i, hole, f"{hole}s") for i in holes])
        fixed, start, codes = [], 0, []
        for i, size, code in events:
            fixed.append(data[start:i])
            codes.append(code)
            start = i + size
        fixed.append(data[start:])
        self._format = struct.Struct("<" + "".join(f"{len(f)}s{c}" for f, c in zip(fixed, codes)) + f"{len(fixed[-1])}s")
        self._args: list = [None] * (2 * len(events) + 1)
        self._args[0::2] = fixed
        self._holes = [k for k, (_, _, code) in enumerate(events) if code != "d"]  # their places among the values

    def pack(self, stamp: bytes, values) -> bytes:
        """The message with ``values`` (as many as sentinels, in their order) and the
        timestamp field ``stamp`` in place (a template is shared by the runs of a process,
        threads included)."""
        v = list(values) if self._reorder is None else list(self._reorder(values))
        for k in self._holes:  # (ascending: each place counts the stamps before it)
            v.insert(k, stamp)
        args = self._args.copy()
        args[1::2] = v
        return self._format.pack(*args)


class SceneTemplate:
    """A ``SceneUpdate`` of ``entities`` (``SceneEntity`` without a timestamp, their changing
    doubles from ``slots``), serialised with a step's timestamp and values: each entity's
    timestamp field first (as protobuf writes it), then its fields."""

    def __init__(self, entities: list[SceneEntity], slots: Slots) -> None:
        for e in entities:
            assert not e.HasField("timestamp"), "a template's entities get the step's timestamp"
        self._parts, self._slots = [e.SerializeToString() for e in entities], slots
        self._packs: dict[int, _Patched] = {}  # by the length of the timestamp field
        self._pack(len(timestamp_field(0.0)))  # (a sentinel missing: an error now)

    def _pack(self, n: int) -> _Patched:
        """The template of the messages whose timestamp field has ``n`` bytes."""
        made = self._packs.get(n)
        if made is None:
            pieces, holes, at = [], [], 0
            for part in self._parts:
                head = _ENTITIES_TAG + _varint(n + len(part))
                holes.append(at + len(head))
                pieces += (head, bytes(n), part)
                at += len(head) + n + len(part)
            made = self._packs[n] = _Patched(b"".join(pieces), self._slots, holes, n)
        return made

    def encode(self, t: float, values) -> bytes:
        ts = timestamp_field(t)
        return self._pack(len(ts)).pack(ts, values)


class TransformTemplate:
    """A ``FrameTransform`` (without its timestamp, the changing doubles from ``slots``),
    serialised with a step's timestamp and values."""

    def __init__(self, transform: FrameTransform, slots: Slots) -> None:
        assert not transform.HasField("timestamp")
        self._pack = _Patched(transform.SerializeToString(), slots)

    def encode(self, t: float, values) -> bytes:
        return timestamp_field(t) + self._pack.pack(b"", values)


def template_entity(name: str, **primitives) -> SceneEntity:
    """:func:`entity` without the timestamp (a template's; the step adds its own)."""
    return SceneEntity(frame_id=WORLD, id=name, **primitives)


def quaternion_pose(x: float, y: float, z: float, qz: float, qw: float) -> Pose:
    """:func:`pose` given the yaw's quaternion (``qz = sin(yaw / 2)``, ``qw = cos(yaw / 2)``)."""
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=0.0, y=0.0, z=qz, w=qw))


def yaw_zw(yaw: float) -> tuple[float, float]:
    """The z, w components of :func:`yaw_quaternion` (x, y are 0)."""
    return math.sin(yaw / 2), math.cos(yaw / 2)


class SerialisedScene:
    """The scene of a family without a template: its :meth:`Family.foxglove_scene`, serialised."""

    def __init__(self, family, metadata: dict[str, str]) -> None:
        self.family, self.metadata = family, metadata

    def encode(self, state: dict, preview: dict | None) -> tuple[bytes, bytes]:
        tf, scene = self.family.foxglove_scene(state, preview, self.metadata)
        return tf.SerializeToString(), scene.SerializeToString()
