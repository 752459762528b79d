"""Where a linear run is drawn: the signal named ``position`` (a state or an output of two
or three components, world frame, z up, metres; a planar one at z = 0), its path over the
run, its planned path over the horizon.  A system without one is seen in its time series
(:mod:`.plot`) only.  ``/tf`` puts the frame ``linear`` at the position."""

from __future__ import annotations

import numpy as np

from ...draw import geometry

POSITION = "position"
WHERE = ("outputs", "states")  # where the position is looked for, in this order


def position(signals: dict) -> np.ndarray | None:
    """The ``position`` of a state (``(3,)``) or preview (``(N, 3)``) message, or ``None``."""
    for kind in WHERE:
        p = signals[kind].get(POSITION)
        if p is not None:
            p = np.asarray(p, dtype=float)
            if p.shape[-1] in (2, 3):
                return p if p.shape[-1] == 3 else np.concatenate([p, np.zeros(p.shape[:-1] + (1,))], axis=-1)
    return None


def foxglove_scene(state: dict, preview: dict | None):
    """``(FrameTransform, SceneUpdate)`` of one step: the position and the planned path."""
    from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
    from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

    from ...draw import foxglove as fx

    t, p = state["t"], position(state)
    at = (0.0, 0.0, 0.0) if p is None else tuple(float(v) for v in p)
    tf = FrameTransform(timestamp=fx.stamp(t), parent_frame_id=fx.WORLD, child_frame_id="linear",
                        translation=Vector3(x=at[0], y=at[1], z=at[2]), rotation=fx.yaw_quaternion(0.0))
    entities = []
    if p is not None:
        entities.append(fx.entity(t, "position", spheres=[SpherePrimitive(pose=fx.pose(*at), size=Vector3(x=0.06, y=0.06, z=0.06),
                                                                            color=fx.color(fx.COM))]))
        plan = None if preview is None else position(preview)
        if plan is not None:
            entities.append(fx.entity(t, "plan_position", lines=[fx.line([at] + [tuple(q) for q in plan.tolist()], fx.PLAN, thickness=2.0)]))
    return tf, SceneUpdate(entities=entities)


class LinearRunScene(geometry.RunScene):
    """The viser handles of one run under ``/runs/<index>``: the path of its position, the
    position now and the plan of the step shown (a label only without a position)."""

    def __init__(self, server, run, index: int) -> None:
        super().__init__(server, run, index)
        sc, root = self.sc, self.root
        self.path = path(run)
        if self.path is not None:
            sc.add_line_segments(f"{root}/path", geometry.segments(self.path, 0.0), colors=self.color, thickness=3, thickness_units="screen")
            self.point = sc.add_icosphere(f"{root}/position", radius=0.04, color=(230, 30, 30))
            self.plan = sc.add_line_segments(f"{root}/plan", geometry.segments(self.path[:2], 0.0), colors=(240, 160, 30),
                                             thickness=2, thickness_units="screen")

    def show(self, k: int) -> None:
        s = self.run.states[k]
        self.label.text = f"{self.run.name}: t = {s['t']:.2f} s, step {s['step']}"
        if self.path is None:
            return
        p = self.path[k]
        self.point.position = tuple(float(v) for v in p)
        self.label.position = (float(p[0]), float(p[1]), float(p[2]) + 0.1)
        preview = self.run.preview(k)
        if preview is not None:
            self.plan.points = geometry.segments(np.vstack([p, position(preview)]), 0.0)


def path(run) -> np.ndarray | None:
    """The position (K, 3) of every state of ``run``, or ``None``."""
    return None if position(run.states[0]) is None else np.array([position(s) for s in run.states])


def plane(run) -> np.ndarray:
    """The points (K, 2) the viewer frames: the position's path, or the origin."""
    p = path(run)
    return np.zeros((1, 2)) if p is None else p[:, :2]
