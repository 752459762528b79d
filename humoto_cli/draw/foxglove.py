"""Foxglove-typed channels of a run, so that the same MCAP opens in Foxglove (or Lichtblick)
with a 3D view: ``/tf`` (``foxglove.FrameTransform``) and ``/scene`` (``foxglove.SceneUpdate``),
protobuf-encoded with the official schemas (``foxglove-schemas-protobuf``).  Each family builds
its scene from the ``/hmt/state`` and ``/hmt/preview`` messages of the step with the
primitives below (world frame, metres, radians; z up).
"""

from __future__ import annotations

import math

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
