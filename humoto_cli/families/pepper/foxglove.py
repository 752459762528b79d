"""Pepper's Foxglove scene (``/tf``: world -> base; ``/scene``: the base disc with its heading,
the body, the CoP and its support square, the planned base path)."""

from __future__ import annotations

import math
from functools import cache

from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

from ...draw import foxglove as fg


def pepper_scene(state: dict, preview: dict | None, support_half_side: float, base_radius: float = 0.25) -> tuple[FrameTransform, SceneUpdate]:
    t, base, body, cop = state["t"], state["base"], state["body"], state["cop"]
    x, y, yaw = base["position"][0], base["position"][1], base["yaw"]
    tf = FrameTransform(timestamp=fg.stamp(t), parent_frame_id=fg.WORLD, child_frame_id="base",
                        translation=Vector3(x=x, y=y, z=0.0), rotation=fg.yaw_quaternion(yaw))
    h = support_half_side
    entities = [
        fg.entity(t, "base", cylinders=[CylinderPrimitive(pose=fg.pose(x, y, 0.05, yaw), size=Vector3(x=2 * base_radius, y=2 * base_radius, z=0.1),
                                                        bottom_scale=1.0, top_scale=1.0, color=fg.color(fg.MASS))],
                lines=[fg.line([(x, y, 0.11), (x + base_radius * math.cos(yaw), y + base_radius * math.sin(yaw), 0.11)], fg.COM)]),
        fg.entity(t, "body", spheres=[SpherePrimitive(pose=fg.pose(*body["position"]), size=Vector3(x=0.08, y=0.08, z=0.08), color=fg.color(fg.BODY))]),
        fg.entity(t, "cop", spheres=[SpherePrimitive(pose=fg.pose(cop[0], cop[1], 0.0), size=Vector3(x=0.02, y=0.02, z=0.02), color=fg.color(fg.COP))]),
        # the CoP square is in world axes around the base (the bounds of p - c_s)
        fg.entity(t, "support", lines=[fg.line(fg.rectangle((x, y), 0.0, (-h, -h), (h, h)), fg.SUPPORT, loop=True)]),
    ]
    if preview is not None:
        entities.append(fg.entity(t, "plan_base", lines=[fg.line([(p[0], p[1], 0.002) for p in preview["base"]], fg.PLAN, thickness=2.0)]))
    return tf, SceneUpdate(entities=entities)


@cache
def scene_encoder(support_half_side: float) -> PepperSceneEncoder:
    """The encoder of the runs with this CoP support (one per process: its templates serve every run)."""
    return PepperSceneEncoder(support_half_side)


class PepperSceneEncoder:
    """:func:`pepper_scene` serialised from templates (:mod:`humoto_cli.draw.foxglove`), one
    per length of the plan, each step's numbers written in."""

    def __init__(self, support_half_side: float, base_radius: float = 0.25) -> None:
        self.h, self.r = support_half_side, base_radius
        s = fg.Slots()
        self._tf = fg.TransformTemplate(FrameTransform(parent_frame_id=fg.WORLD, child_frame_id="base", translation=Vector3(x=s(), y=s(), z=0.0),
                                                       rotation=Quaternion(x=0.0, y=0.0, z=s(), w=s())), s)
        self._scenes: dict[int | None, fg.SceneTemplate] = {}

    def encode(self, state: dict, preview: dict | None) -> tuple[bytes, bytes]:
        t, base, body, cop = state["t"], state["base"], state["body"], state["cop"]
        x, y, yaw = base["position"][0], base["position"][1], base["yaw"]
        h, r = self.h, self.r
        shape = None if preview is None else len(preview["base"])
        scene = self._scenes.get(shape)
        if scene is None:
            scene = self._scenes[shape] = self._template(shape)
        qz, qw = fg.yaw_zw(yaw)
        v = [x, y, qz, qw, x, y, x + r * math.cos(yaw), y + r * math.sin(yaw), *body["position"], cop[0], cop[1]]
        v += (x - h, y - h, x + h, y - h, x + h, y + h, x - h, y + h)  # fg.rectangle((x, y), 0.0, (-h, -h), (h, h)), exactly
        if preview is not None:  # (a loop of ``+=``: half the cost of ``chain.from_iterable`` on these short points)
            for point in preview["base"]:
                v += point
        return self._tf.encode(t, (x, y, qz, qw)), scene.encode(t, v)

    def _template(self, plan: int | None) -> fg.SceneTemplate:
        """The entities of :func:`pepper_scene` in its order, a sentinel for every number a step changes."""
        s, r = fg.Slots(), self.r
        entities = [
            fg.template_entity("base", cylinders=[CylinderPrimitive(pose=fg.quaternion_pose(s(), s(), 0.05, s(), s()), size=Vector3(x=2 * r, y=2 * r, z=0.1),
                                                                    bottom_scale=1.0, top_scale=1.0, color=fg.color(fg.MASS))],
                               lines=[fg.line([(s(), s(), 0.11), (s(), s(), 0.11)], fg.COM)]),
            fg.template_entity("body", spheres=[SpherePrimitive(pose=fg.pose(s(), s(), s()), size=Vector3(x=0.08, y=0.08, z=0.08), color=fg.color(fg.BODY))]),
            fg.template_entity("cop", spheres=[SpherePrimitive(pose=fg.pose(s(), s(), 0.0), size=Vector3(x=0.02, y=0.02, z=0.02), color=fg.color(fg.COP))]),
            fg.template_entity("support", lines=[fg.line([(s(), s(), 0.001) for _ in range(4)], fg.SUPPORT, loop=True)]),
        ]
        if plan is not None:
            entities.append(fg.template_entity("plan_base", lines=[fg.line([(s(), s(), 0.002) for _ in range(plan)], fg.PLAN, thickness=2.0)]))
        return fg.SceneTemplate(entities, s)
