"""Walking's Foxglove scene (``/tf``: world -> com; ``/scene``: feet, support, CoM, CoP and the
plan; WPG v.03's external force), built from the step's ``/hmt/state`` and ``/hmt/preview``."""

from __future__ import annotations

from functools import cache
from math import cos, sin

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


#: scene templates an encoder keeps (a run has a few shapes; a CoM height of its own each
#: would make one per step)
_TEMPLATES = 64


@cache
def scene_encoder(foot_size: tuple[float, float]) -> WalkingSceneEncoder:
    """The encoder of the robots with feet of this size (one per process: its templates serve
    every run)."""
    return WalkingSceneEncoder(foot_size)


class WalkingSceneEncoder:
    """:func:`walking_scene` serialised from templates (:mod:`humoto_cli.draw.foxglove`): one
    per shape of the scene (the force drawn or not, the plan's lengths and the height of its
    CoM line, the CoM's: the robot's CoM height), each step's numbers written in."""

    def __init__(self, foot_size: tuple[float, float]) -> None:
        self.foot_size = foot_size
        self._tf = _transform_template()
        self._scenes: dict[tuple, fg.SceneTemplate] = {}
        self._support: tuple | None = None  # (the support's frame and bounds, its corners)

    def encode(self, state: dict, preview: dict | None) -> tuple[bytes, bytes]:
        t, com, cop, feet = state["t"], state["com"]["position"], state["cop"], state["feet"]
        force = state["wrench"]["force"] if "wrench" in state else None
        shape = (tuple(feet), force is not None,
                 None if preview is None else (len(preview["cop"]), len(preview["com"]), len(preview["footsteps"]), com[2]))
        scene = self._scenes.get(shape)
        if scene is None:
            if len(self._scenes) >= _TEMPLATES:
                self._scenes.clear()
            scene = self._scenes[shape] = self._template(*shape)
        v = []
        for f in feet.values():
            p, half = f["position"], f["yaw"] / 2
            v += (p[0], p[1], p[2] + 0.005, sin(half), cos(half))  # (fg.yaw_quaternion)
        v += com
        v += cop
        if force is not None:
            v += com
            v += [c + 0.02 * fc for c, fc in zip(com, force)]
        v += self._corners(state["support"])
        if preview is not None:  # (a loop of ``+=``: half the cost of ``chain.from_iterable`` on these short points)
            for points in (preview["cop"], preview["com"], preview["footsteps"]):
                for point in points:
                    v += point
        return self._tf.encode(t, com), scene.encode(t, v)

    def _corners(self, support: dict) -> list[float]:
        """The support rectangle's corners [x, y, ...] (the last support's, while it holds)."""
        frame = support["frame"]
        key = (*frame["position"], frame["yaw"], *support["cop_lower"], *support["cop_upper"])
        last = self._support
        if last is None or last[0] != key:
            last = self._support = key, fg.rectangle_xy(frame["position"], frame["yaw"], support["cop_lower"], support["cop_upper"])
        return last[1]

    def _template(self, sides: tuple[str, ...], force: bool, plan: tuple[int, int, int, float] | None) -> fg.SceneTemplate:
        """The entities of :func:`walking_scene` in its order, a sentinel for every number a step changes."""
        s = fg.Slots()
        length, width = self.foot_size
        entities = [fg.template_entity(f"foot_{side}", cubes=[CubePrimitive(pose=fg.quaternion_pose(s(), s(), s(), s(), s()),
                                                                            size=Vector3(x=length, y=width, z=0.01), color=fg.color(fg.MASS))])
                    for side in sides]
        entities.append(fg.template_entity("com", spheres=[SpherePrimitive(pose=fg.pose(s(), s(), s()), size=Vector3(x=0.05, y=0.05, z=0.05),
                                                                           color=fg.color(fg.COM))]))
        entities.append(fg.template_entity("cop", spheres=[SpherePrimitive(pose=fg.pose(s(), s(), 0.0), size=Vector3(x=0.02, y=0.02, z=0.02),
                                                                           color=fg.color(fg.COP))]))
        if force:
            entities.append(fg.template_entity("force", lines=[fg.line([s.many(3), s.many(3)], (0.8, 0.0, 0.5, 1.0))]))
        entities.append(fg.template_entity("support", lines=[fg.line([(s(), s(), 0.001) for _ in range(4)], fg.SUPPORT, loop=True)]))
        if plan is not None:
            n_cop, n_com, n_steps, z = plan
            entities.append(fg.template_entity("plan_cop", lines=[fg.line([(s(), s(), 0.002) for _ in range(n_cop)], fg.COP, thickness=2.0)]))
            entities.append(fg.template_entity("plan_com", lines=[fg.line([(s(), s(), z) for _ in range(n_com)], fg.PLAN, thickness=2.0)]))
            entities.append(fg.template_entity("plan_footsteps", cubes=[
                CubePrimitive(pose=fg.pose(s(), s(), 0.002), size=Vector3(x=length, y=width, z=0.004), color=fg.color(fg.PLAN))
                for _ in range(n_steps)]))
        return fg.SceneTemplate(entities, s)


def _transform_template() -> fg.TransformTemplate:
    s = fg.Slots()
    return fg.TransformTemplate(FrameTransform(parent_frame_id=fg.WORLD, child_frame_id="com", translation=Vector3(x=s(), y=s(), z=s()),
                                               rotation=fg.yaw_quaternion(0.0)), s)
