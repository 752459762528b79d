"""Geometry shared by the families' viewer scenes (viser): line segments of a path (decimated
for long runs), closed loops, rectangles of a frame, yaw rotations, the colours of runs.
World frame, z up, metres."""

from __future__ import annotations

import math

import numpy as np

#: one colour per run when several are overlaid (RGB 0-255)
PALETTE = ((40, 110, 255), (230, 70, 40), (30, 160, 60), (150, 60, 200), (200, 140, 20))
#: paths are drawn with at most this many segments (a 10,000-step log is decimated evenly)
MAX_SEGMENTS = 1500


def yaw_wxyz(yaw: float) -> tuple[float, float, float, float]:
    """The rotation by ``yaw`` about z as a quaternion (w, x, y, z)."""
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


def segments(points: np.ndarray, z: float) -> np.ndarray:
    """Consecutive points as line segments (M-1, 2, 3), decimated to ``MAX_SEGMENTS``; 2-D
    points are put at height ``z``."""
    if len(points) > MAX_SEGMENTS + 1:
        points = points[np.unique(np.linspace(0, len(points) - 1, MAX_SEGMENTS + 1).round().astype(int))]
    p = np.column_stack([points[:, :2], np.full(len(points), z)]) if points.shape[1] == 2 else points
    if len(p) < 2:
        p = np.vstack([p, p])
    return np.stack([p[:-1], p[1:]], axis=1).astype(np.float32)


def loop(corners: np.ndarray, z: float) -> np.ndarray:
    """The closed polygon through ``corners`` (K, 2) at height ``z`` as segments (K, 2, 3)."""
    p = np.column_stack([corners, np.full(len(corners), z)])
    return np.stack([p, np.roll(p, -1, axis=0)], axis=1).astype(np.float32)


def rectangle(center, yaw: float, lower, upper) -> np.ndarray:
    """The corners (4, 2) of the box ``lower <= local <= upper`` of a frame at ``center``, ``yaw``:
    ``center + local R`` with ``R = [[cos, sin], [-sin, cos]]`` (the product by BLAS; the
    arrays made from flat tuples, half the cost of nested ones: a walking log makes one per
    support)."""
    c, s = math.cos(yaw), math.sin(yaw)
    (l0, l1), (u0, u1) = lower, upper
    corners = np.dot(np.array((l0, l1, u0, l1, u0, u1, l0, u1)).reshape(4, 2), np.array((c, s, -s, c)).reshape(2, 2))
    corners += np.array(center[:2])
    return corners


def cop_of(run) -> np.ndarray:
    """The CoP [x, y] (world) of every state of a run (a field every legged or wheeled
    family's state carries)."""
    return np.array([s["cop"] for s in run.states]).reshape(-1, 2)


class RunScene:
    """What the families' viewer scenes share: the run, its colour, its root ``/runs/<i>``, a
    label, and the CoP path with the current CoP (viser's scene API on ``server.scene``)."""

    def __init__(self, server, run, index: int) -> None:
        self.run, self.sc = run, server.scene
        self.color = PALETTE[index % len(PALETTE)]
        self.root = f"/runs/{index}"
        self.label = self.sc.add_label(f"{self.root}/label", text="", position=(0.0, 0.0, 0.0), anchor="bottom-left")

    def add_cop(self) -> None:
        self.sc.add_line_segments(f"{self.root}/cop_path", segments(cop_of(self.run), 0.002), colors=(30, 160, 60), thickness=2,
                                  thickness_units="screen")
        self.cop = self.sc.add_icosphere(f"{self.root}/cop", radius=0.012, color=(30, 160, 60))

    def show_cop(self, state: dict) -> None:
        self.cop.position = (state["cop"][0], state["cop"][1], 0.0)
