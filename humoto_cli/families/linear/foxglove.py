"""A linear run's Foxglove channels serialised from templates (:mod:`humoto_cli.draw.foxglove`):
what :func:`.scene.foxglove_scene` builds, each step's numbers written in."""

from __future__ import annotations

from functools import cache

from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

from ...draw import foxglove as fg
from .scene import POSITION, WHERE


def _position(state: dict) -> list[float] | None:
    """:func:`.scene.position` of a state message, on its lists: [x, y, z] or ``None``."""
    for kind in WHERE:
        p = state[kind].get(POSITION)
        if p is not None and len(p) in (2, 3):
            return p if len(p) == 3 else [p[0], p[1], 0.0]
    return None


def _plan(preview: dict) -> list[list[float]] | None:
    """:func:`.scene.position` of a preview message: its rows [x, y, z], or ``None``."""
    for kind in WHERE:
        p = preview[kind].get(POSITION)
        if p is not None and p and len(p[0]) in (2, 3):
            return p if len(p[0]) == 3 else [[q[0], q[1], 0.0] for q in p]
    return None


@cache
def scene_encoder() -> LinearSceneEncoder:
    """The encoder of every linear run (one per process: its templates serve every run)."""
    return LinearSceneEncoder()


class LinearSceneEncoder:
    """:func:`.scene.foxglove_scene` serialised: one template per length of the plan."""

    def __init__(self) -> None:
        s = fg.Slots()
        self._tf = fg.TransformTemplate(FrameTransform(parent_frame_id=fg.WORLD, child_frame_id="linear",
                                                       translation=Vector3(x=s(), y=s(), z=s()), rotation=fg.yaw_quaternion(0.0)), s)
        self._scenes: dict[int | None, fg.SceneTemplate] = {}

    def encode(self, state: dict, preview: dict | None) -> tuple[bytes, bytes]:
        t, at = state["t"], _position(state)
        if at is None:
            return self._tf.encode(t, (0.0, 0.0, 0.0)), b""  # (no entity: an empty SceneUpdate)
        plan = None if preview is None else _plan(preview)
        shape = None if plan is None else len(plan)
        scene = self._scenes.get(shape)
        if scene is None:
            scene = self._scenes[shape] = self._template(shape)
        v = list(at)
        if plan is not None:
            v += at  # the planned path starts at the position
            for q in plan:
                v += q
        return self._tf.encode(t, at), scene.encode(t, v)

    def _template(self, plan: int | None) -> fg.SceneTemplate:
        s = fg.Slots()
        entities = [fg.template_entity("position", spheres=[SpherePrimitive(pose=fg.pose(s(), s(), s()), size=Vector3(x=0.06, y=0.06, z=0.06),
                                                                            color=fg.color(fg.COM))])]
        if plan is not None:
            entities.append(fg.template_entity("plan_position", lines=[fg.line([s.many(3) for _ in range(plan + 1)], fg.PLAN, thickness=2.0)]))
        return fg.SceneTemplate(entities, s)
