"""Foxglove-typed channels of a run, so that the same MCAP opens in Foxglove (or Lichtblick)
with a 3D view: ``/tf`` (``foxglove.FrameTransform``: world → com for walking, world → base for
Pepper) and ``/scene`` (``foxglove.SceneUpdate``: feet, support, CoM, CoP and the plan; or
Pepper's base disc, body and support square), protobuf-encoded with the official schemas
(``foxglove-schemas-protobuf``).

Both are built from the ``/hmt/state`` and ``/hmt/preview`` messages of the step, so the poses
are those values (world frame, metres, radians; z up).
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

CHANNELS = {"/tf": FrameTransform, "/scene": SceneUpdate}
WORLD = "world"
_FOOT, _COM, _COP, _PLAN, _SUPPORT, _BODY = ((0.25, 0.45, 1.0, 0.8), (0.9, 0.1, 0.1, 1.0), (0.1, 0.7, 0.2, 1.0),
                                            (0.9, 0.6, 0.1, 0.8), (0.1, 0.7, 0.2, 0.6), (0.6, 0.3, 0.9, 1.0))


def yaw_quaternion(yaw: float) -> Quaternion:
    """The rotation by ``yaw`` about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def _stamp(t: float) -> Timestamp:
    ns = int(round(t * 1e9))
    return Timestamp(seconds=ns // 10**9, nanos=ns % 10**9)


def _pose(x: float, y: float, z: float, yaw: float = 0.0) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=yaw_quaternion(yaw))


def _color(c) -> Color:
    return Color(r=c[0], g=c[1], b=c[2], a=c[3])


def _line(points, color, loop: bool = False, thickness: float = 3.0) -> LinePrimitive:
    return LinePrimitive(type=LinePrimitive.LINE_LOOP if loop else LinePrimitive.LINE_STRIP, pose=_pose(0, 0, 0),
                         thickness=thickness, scale_invariant=True, color=_color(color),
                         points=[Point3(x=p[0], y=p[1], z=p[2] if len(p) > 2 else 0.0) for p in points])


def _entity(t: float, name: str, **primitives) -> SceneEntity:
    return SceneEntity(timestamp=_stamp(t), frame_id=WORLD, id=name, **primitives)


def _rectangle(center, yaw: float, lower, upper) -> list[tuple[float, float, float]]:
    """The corners of the box ``lower <= local <= upper`` of a frame at ``center``, ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(lower[0], lower[1]), (upper[0], lower[1]), (upper[0], upper[1]), (lower[0], upper[1])]
    return [(center[0] + c * x - s * y, center[1] + s * x + c * y, 0.001) for x, y in corners]


def walking_scene(state: dict, preview: dict | None, foot_size: tuple[float, float]) -> tuple[FrameTransform, SceneUpdate]:
    t, com, cop = state["t"], state["com"]["position"], state["cop"]
    tf = FrameTransform(timestamp=_stamp(t), parent_frame_id=WORLD, child_frame_id="com",
                        translation=Vector3(x=com[0], y=com[1], z=com[2]), rotation=yaw_quaternion(0.0))
    length, width = foot_size
    entities = [
        _entity(t, f"foot_{side}", cubes=[CubePrimitive(pose=_pose(f["position"][0], f["position"][1], f["position"][2] + 0.005, f["yaw"]),
                                                        size=Vector3(x=length, y=width, z=0.01), color=_color(_FOOT))])
        for side, f in state["feet"].items()]
    entities.append(_entity(t, "com", spheres=[SpherePrimitive(pose=_pose(*com), size=Vector3(x=0.05, y=0.05, z=0.05), color=_color(_COM))]))
    entities.append(_entity(t, "cop", spheres=[SpherePrimitive(pose=_pose(cop[0], cop[1], 0.0), size=Vector3(x=0.02, y=0.02, z=0.02),
                                                               color=_color(_COP))]))
    if "wrench" in state:  # WPG v.03: the external force on the CoM, 0.02 m per N
        f = state["wrench"]["force"]
        entities.append(_entity(t, "force", lines=[_line([tuple(com), tuple(c + 0.02 * fc for c, fc in zip(com, f))], (0.8, 0.0, 0.5, 1.0))]))
    sup = state["support"]
    entities.append(_entity(t, "support", lines=[_line(_rectangle(sup["frame"]["position"], sup["frame"]["yaw"], sup["cop_lower"],
                                                                  sup["cop_upper"]), _SUPPORT, loop=True)]))
    if preview is not None:
        entities.append(_entity(t, "plan_cop", lines=[_line([(p[0], p[1], 0.002) for p in preview["cop"]], _COP, thickness=2.0)]))
        entities.append(_entity(t, "plan_com", lines=[_line([(p[0], p[1], com[2]) for p in preview["com"]], _PLAN, thickness=2.0)]))
        entities.append(_entity(t, "plan_footsteps", cubes=[
            CubePrimitive(pose=_pose(p[0], p[1], 0.002), size=Vector3(x=length, y=width, z=0.004), color=_color(_PLAN))
            for p in preview["footsteps"]]))
    return tf, SceneUpdate(entities=entities)


def pepper_scene(state: dict, preview: dict | None, support_half_side: float, base_radius: float = 0.25) -> tuple[FrameTransform, SceneUpdate]:
    t, base, body, cop = state["t"], state["base"], state["body"], state["cop"]
    x, y, yaw = base["position"][0], base["position"][1], base["yaw"]
    tf = FrameTransform(timestamp=_stamp(t), parent_frame_id=WORLD, child_frame_id="base",
                        translation=Vector3(x=x, y=y, z=0.0), rotation=yaw_quaternion(yaw))
    h = support_half_side
    entities = [
        _entity(t, "base", cylinders=[CylinderPrimitive(pose=_pose(x, y, 0.05, yaw), size=Vector3(x=2 * base_radius, y=2 * base_radius, z=0.1),
                                                        bottom_scale=1.0, top_scale=1.0, color=_color(_FOOT))],
                lines=[_line([(x, y, 0.11), (x + base_radius * math.cos(yaw), y + base_radius * math.sin(yaw), 0.11)], _COM)]),
        _entity(t, "body", spheres=[SpherePrimitive(pose=_pose(*body["position"]), size=Vector3(x=0.08, y=0.08, z=0.08), color=_color(_BODY))]),
        _entity(t, "cop", spheres=[SpherePrimitive(pose=_pose(cop[0], cop[1], 0.0), size=Vector3(x=0.02, y=0.02, z=0.02), color=_color(_COP))]),
        # the CoP square is in world axes around the base (the bounds of p - c_s)
        _entity(t, "support", lines=[_line(_rectangle((x, y), 0.0, (-h, -h), (h, h)), _SUPPORT, loop=True)]),
    ]
    if preview is not None:
        entities.append(_entity(t, "plan_base", lines=[_line([(p[0], p[1], 0.002) for p in preview["base"]], _PLAN, thickness=2.0)]))
    return tf, SceneUpdate(entities=entities)
