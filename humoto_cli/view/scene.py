"""The 3D scene of one run in viser, and how it shows one control step.

Walking: feet as boxes with their yaw (the swinging foot where its trajectory is), the region
that holds the CoP now, the CoM and CoP paths and their current points, the plan of the step
(CoP path and footsteps), every foot placement of the run, and for WPG v.03 the external
force on the CoM (``FORCE_SCALE`` m per N).  Pepper: the base disc with its
heading, the body mass, the CoP and its square, the base and CoP paths, the wheel speeds as
labels at the wheels.  World frame, z up, metres.
"""

from __future__ import annotations

import math

import numpy as np

from .runs import Run

#: one colour per run when several are overlaid (RGB 0-255)
PALETTE = ((40, 110, 255), (230, 70, 40), (30, 160, 60), (150, 60, 200), (200, 140, 20))
_MAX_PLAN_STEPS = 8
FORCE_SCALE = 0.02  # m per N for the drawn external force


def _yaw_wxyz(yaw: float) -> tuple[float, float, float, float]:
    return (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


#: paths are drawn with at most this many segments (a 10,000-step log is decimated evenly)
MAX_SEGMENTS = 1500


def _segments(points: np.ndarray, z: float) -> np.ndarray:
    """Consecutive points as line segments (M-1, 2, 3), decimated to ``MAX_SEGMENTS``."""
    if len(points) > MAX_SEGMENTS + 1:
        points = points[np.unique(np.linspace(0, len(points) - 1, MAX_SEGMENTS + 1).round().astype(int))]
    p = np.column_stack([points[:, :2], np.full(len(points), z)]) if points.shape[1] == 2 else points
    if len(p) < 2:
        p = np.vstack([p, p])
    return np.stack([p[:-1], p[1:]], axis=1).astype(np.float32)


def _loop(corners: np.ndarray, z: float) -> np.ndarray:
    p = np.column_stack([corners, np.full(len(corners), z)])
    return np.stack([p, np.roll(p, -1, axis=0)], axis=1).astype(np.float32)


def _rectangle(center, yaw: float, lower, upper) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([(lower[0], lower[1]), (upper[0], lower[1]), (upper[0], upper[1]), (lower[0], upper[1])])
    return np.asarray(center)[:2] + local @ np.array([[c, s], [-s, c]])


class RunScene:
    """The handles of one run under ``/runs/<i>`` and :meth:`show` to put them at a step."""

    def __init__(self, server, run: Run, index: int, foot_size: tuple[float, float] = (0.137, 0.058),
                 wheel_positions: np.ndarray | None = None) -> None:
        self.run, self.server = run, server
        color = PALETTE[index % len(PALETTE)]
        root = f"/runs/{index}"
        sc = server.scene
        cop = run.cop()
        self.label = sc.add_label(f"{root}/label", text="", position=(0.0, 0.0, 0.0), anchor="bottom-left")
        sc.add_line_segments(f"{root}/cop_path", _segments(cop, 0.002), colors=(30, 160, 60), thickness=2, thickness_units="screen")
        self.cop = sc.add_icosphere(f"{root}/cop", radius=0.012, color=(30, 160, 60))
        if run.family == "walking":
            com = run.mass_position()
            sc.add_line_segments(f"{root}/com_path", _segments(com, 0.0), colors=color, thickness=3, thickness_units="screen")
            self.com = sc.add_icosphere(f"{root}/com", radius=0.03, color=(230, 30, 30))
            length, width = foot_size
            self.feet = {side: sc.add_box(f"{root}/feet/{side}", color=color, dimensions=(length, width, 0.01))
                         for side in ("left", "right")}
            placements = {(round(f["position"][0], 4), round(f["position"][1], 4), round(f["yaw"], 4))
                          for s in run.states for f in s["feet"].values() if f["position"][2] <= 1e-6}
            for j, (x, y, yaw) in enumerate(sorted(placements)):
                sc.add_box(f"{root}/placements/{j}", color=color, dimensions=(length, width, 0.002), opacity=0.25,
                           position=(x, y, 0.001), wxyz=_yaw_wxyz(yaw))
            self.support = sc.add_line_segments(f"{root}/support", _loop(np.zeros((4, 2)), 0.003), colors=(30, 160, 60),
                                                thickness=3, thickness_units="screen")
            self.plan_cop = sc.add_line_segments(f"{root}/plan/cop", _segments(np.zeros((2, 2)), 0.004), colors=(240, 160, 30),
                                                 thickness=2, thickness_units="screen")
            self.plan_steps = [sc.add_box(f"{root}/plan/footsteps/{j}", color=(240, 160, 30), dimensions=(length, width, 0.004),
                                          opacity=0.6, visible=False) for j in range(_MAX_PLAN_STEPS)]
            # WPG v.03: the external force on the CoM, FORCE_SCALE m per N
            self.force = sc.add_line_segments(f"{root}/force", _segments(np.zeros((2, 3)), 0.0), colors=(200, 0, 120),
                                              thickness=4, thickness_units="screen", visible="wrench" in run.states[0])
        else:
            base = run.base()
            sc.add_line_segments(f"{root}/base_path", _segments(base[:, :2], 0.0), colors=color, thickness=3, thickness_units="screen")
            self.base = sc.add_cylinder(f"{root}/base", radius=0.25, height=0.1, color=color, opacity=0.7)
            self.heading = sc.add_line_segments(f"{root}/heading", _segments(np.zeros((2, 2)), 0.11), colors=(230, 30, 30),
                                                thickness=4, thickness_units="screen")
            self.body = sc.add_icosphere(f"{root}/body", radius=0.05, color=(150, 60, 200))
            self.support = sc.add_line_segments(f"{root}/support", _loop(np.zeros((4, 2)), 0.003), colors=(30, 160, 60),
                                                thickness=3, thickness_units="screen")
            self.plan_base = sc.add_line_segments(f"{root}/plan/base", _segments(np.zeros((2, 2)), 0.004), colors=(240, 160, 30),
                                                  thickness=2, thickness_units="screen")
            self.wheel_positions = np.zeros((3, 2)) if wheel_positions is None else wheel_positions
            self.wheels = [sc.add_label(f"{root}/wheels/{w}", text="", position=(0.0, 0.0, 0.12)) for w in range(len(self.wheel_positions))]

    def show(self, k: int) -> None:
        """Put the scene at step ``k`` of the run."""
        s, run = self.run.states[k], self.run
        self.cop.position = (s["cop"][0], s["cop"][1], 0.0)
        preview = run.preview(k)
        if run.family == "walking":
            c = s["com"]["position"]
            self.com.position = tuple(c)
            self.label.position = (c[0], c[1], c[2] + 0.1)
            self.label.text = f"{run.name}: t = {s['t']:.2f} s, step {s['step']}, {s['support']['phase']}"
            for side, f in s["feet"].items():
                self.feet[side].position = (f["position"][0], f["position"][1], f["position"][2] + 0.005)
                self.feet[side].wxyz = _yaw_wxyz(f["yaw"])
            if "wrench" in s:
                f = np.asarray(s["wrench"]["force"])
                self.force.points = _segments(np.array([c, np.asarray(c) + FORCE_SCALE * f]), 0.0)
            sup = s["support"]
            self.support.points = _loop(_rectangle(sup["frame"]["position"], sup["frame"]["yaw"], sup["cop_lower"], sup["cop_upper"]), 0.003)
            if preview is not None:
                self.plan_cop.points = _segments(np.array(preview["cop"]), 0.004)
                steps = preview["footsteps"]
                for j, box in enumerate(self.plan_steps):
                    box.visible = j < len(steps)
                    if j < len(steps):
                        box.position = (steps[j][0], steps[j][1], 0.002)
        else:
            b, d = s["base"], s["body"]
            x, y, yaw = b["position"][0], b["position"][1], b["yaw"]
            self.base.position = (x, y, 0.05)  # a disc: its axis is z, the heading line shows the yaw
            self.heading.points = _segments(np.array([[x, y], [x + 0.3 * math.cos(yaw), y + 0.3 * math.sin(yaw)]]), 0.11)
            self.body.position = tuple(d["position"])
            self.label.position = (d["position"][0], d["position"][1], d["position"][2] + 0.15)
            self.label.text = f"{run.name}: t = {s['t']:.2f} s, step {s['step']}"
            half = run.metadata.get("hmt", {}).get("cop_half_side")
            h = float(half) if half else 0.0495
            self.support.points = _loop(_rectangle((x, y), 0.0, (-h, -h), (h, h)), 0.003)
            if preview is not None:
                self.plan_base.points = _segments(np.array(preview["base"]), 0.004)
            c, si = math.cos(yaw), math.sin(yaw)
            for w, label in enumerate(self.wheels):
                px, py = self.wheel_positions[w]
                label.position = (x + c * px - si * py, y + si * px + c * py, 0.12)
                v, sat = s["wheels"]["velocity"][w], s["wheels"]["saturated"][w]
                label.text = f"{v:+.2f} rad/s" + (" SAT" if sat else "")
