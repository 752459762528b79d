"""Pepper's scene in the viewer (viser): the base disc with its heading, the body mass, the
CoP and its square, the base and CoP paths, the planned base path, the wheel speeds as labels
at the wheels.  World frame, z up, metres."""

from __future__ import annotations

import json
import math

import numpy as np

from ...draw.geometry import RunScene, cop_of as cop, loop, rectangle, segments


def base(run) -> np.ndarray:
    """[x, y, yaw] of the base of every state."""
    return np.array([[*s["base"]["position"], s["base"]["yaw"]] for s in run.states]).reshape(-1, 3)


def body(run) -> np.ndarray:
    """The body [x, y, z] of every state."""
    return np.array([s["body"]["position"] for s in run.states]).reshape(-1, 3)


def cop_half_side(run) -> float | None:
    half = run.metadata.get("hmt", {}).get("cop_half_side")
    return float(half) if half else None


class PepperScene(RunScene):
    def __init__(self, server, run, index: int) -> None:
        super().__init__(server, run, index)
        self.add_cop()
        color, root, sc = self.color, self.root, self.sc
        sc.add_line_segments(f"{root}/base_path", segments(base(run)[:, :2], 0.0), colors=color, thickness=3, thickness_units="screen")
        self.base = sc.add_cylinder(f"{root}/base", radius=0.25, height=0.1, color=color, opacity=0.7)
        self.heading = sc.add_line_segments(f"{root}/heading", segments(np.zeros((2, 2)), 0.11), colors=(230, 30, 30),
                                            thickness=4, thickness_units="screen")
        self.body = sc.add_icosphere(f"{root}/body", radius=0.05, color=(150, 60, 200))
        self.support = sc.add_line_segments(f"{root}/support", loop(np.zeros((4, 2)), 0.003), colors=(30, 160, 60),
                                            thickness=3, thickness_units="screen")
        self.plan_base = sc.add_line_segments(f"{root}/plan/base", segments(np.zeros((2, 2)), 0.004), colors=(240, 160, 30),
                                              thickness=2, thickness_units="screen")
        wheels = json.loads(run.metadata.get("hmt", {}).get("wheel_positions", "[]"))
        self.wheel_positions = np.array(wheels, dtype=float).reshape(-1, 2) if wheels else np.zeros((3, 2))
        self.wheels = [sc.add_label(f"{root}/wheels/{w}", text="", position=(0.0, 0.0, 0.12)) for w in range(len(self.wheel_positions))]
        half = cop_half_side(run)
        self.half = 0.0495 if half is None else half

    def show(self, k: int) -> None:
        """Put the scene at step ``k`` of the run."""
        s, run = self.run.states[k], self.run
        self.show_cop(s)
        preview = run.preview(k)
        b, d = s["base"], s["body"]
        x, y, yaw = b["position"][0], b["position"][1], b["yaw"]
        self.base.position = (x, y, 0.05)  # a disc: its axis is z, the heading line shows the yaw
        self.heading.points = segments(np.array([[x, y], [x + 0.3 * math.cos(yaw), y + 0.3 * math.sin(yaw)]]), 0.11)
        self.body.position = tuple(d["position"])
        self.label.position = (d["position"][0], d["position"][1], d["position"][2] + 0.15)
        self.label.text = f"{run.name}: t = {s['t']:.2f} s, step {s['step']}"
        h = self.half
        self.support.points = loop(rectangle((x, y), 0.0, (-h, -h), (h, h)), 0.003)
        if preview is not None:
            self.plan_base.points = segments(np.array(preview["base"]), 0.004)
        c, si = math.cos(yaw), math.sin(yaw)
        for w, label in enumerate(self.wheels):
            px, py = self.wheel_positions[w]
            label.position = (x + c * px - si * py, y + si * px + c * py, 0.12)
            v, sat = s["wheels"]["velocity"][w], s["wheels"]["saturated"][w]
            label.text = f"{v:+.2f} rad/s" + (" SAT" if sat else "")
