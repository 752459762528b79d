"""Walking's Foxglove scene (``/tf``: world -> com; ``/scene``: feet, support, CoM, CoP and the
plan; WPG v.03's external force), built from the step's ``/hmt/state`` and ``/hmt/preview``."""

from __future__ import annotations

from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

from ...draw import foxglove as fg


def walking_scene(state: dict, preview: dict | None, foot_size: tuple[float, float]) -> tuple[FrameTransform, SceneUpdate]:
    t, com, cop = state["t"], state["com"]["position"], state["cop"]
    tf = FrameTransform(timestamp=fg.stamp(t), parent_frame_id=fg.WORLD, child_frame_id="com",
                        translation=Vector3(x=com[0], y=com[1], z=com[2]), rotation=fg.yaw_quaternion(0.0))
    length, width = foot_size
    entities = [
        fg.entity(t, f"foot_{side}", cubes=[CubePrimitive(pose=fg.pose(f["position"][0], f["position"][1], f["position"][2] + 0.005, f["yaw"]),
                                                        size=Vector3(x=length, y=width, z=0.01), color=fg.color(fg.MASS))])
        for side, f in state["feet"].items()]
    entities.append(fg.entity(t, "com", spheres=[SpherePrimitive(pose=fg.pose(*com), size=Vector3(x=0.05, y=0.05, z=0.05), color=fg.color(fg.COM))]))
    entities.append(fg.entity(t, "cop", spheres=[SpherePrimitive(pose=fg.pose(cop[0], cop[1], 0.0), size=Vector3(x=0.02, y=0.02, z=0.02),
                                                               color=fg.color(fg.COP))]))
    if "wrench" in state:  # WPG v.03: the external force on the CoM, 0.02 m per N
        f = state["wrench"]["force"]
        entities.append(fg.entity(t, "force", lines=[fg.line([tuple(com), tuple(c + 0.02 * fc for c, fc in zip(com, f))], (0.8, 0.0, 0.5, 1.0))]))
    sup = state["support"]
    entities.append(fg.entity(t, "support", lines=[fg.line(fg.rectangle(sup["frame"]["position"], sup["frame"]["yaw"], sup["cop_lower"],
                                                                  sup["cop_upper"]), fg.SUPPORT, loop=True)]))
    if preview is not None:
        entities.append(fg.entity(t, "plan_cop", lines=[fg.line([(p[0], p[1], 0.002) for p in preview["cop"]], fg.COP, thickness=2.0)]))
        entities.append(fg.entity(t, "plan_com", lines=[fg.line([(p[0], p[1], com[2]) for p in preview["com"]], fg.PLAN, thickness=2.0)]))
        entities.append(fg.entity(t, "plan_footsteps", cubes=[
            CubePrimitive(pose=fg.pose(p[0], p[1], 0.002), size=Vector3(x=length, y=width, z=0.004), color=fg.color(fg.PLAN))
            for p in preview["footsteps"]]))
    return tf, SceneUpdate(entities=entities)
