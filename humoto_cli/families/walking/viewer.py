"""Walking's scene in the viewer (viser): feet as boxes with their yaw (the swinging foot where
its trajectory is), the region that holds the CoP now, the CoM and CoP paths and their current
points, the plan of the step (CoP path and footsteps), every foot placement of the run, and for
WPG v.03 the external force on the CoM (``FORCE_SCALE`` m per N).  World frame, z up, metres."""

from __future__ import annotations

import json

import numpy as np

from ...draw.geometry import RunScene, cop_of as cop, loop, rectangle, segments, yaw_wxyz

_MAX_PLAN_STEPS = 8
FORCE_SCALE = 0.02  # m per N for the drawn external force


def com(run) -> np.ndarray:
    """The CoM [x, y, z] of every state of the run."""
    return np.array([s["com"]["position"] for s in run.states]).reshape(-1, 3)


def foot_size(run) -> tuple[float, float]:
    return tuple(json.loads(run.metadata.get("hmt", {}).get("foot_size", "[0.1372, 0.058]")))


class WalkingScene(RunScene):
    """The handles of one run under ``/runs/<i>`` and :meth:`show` to put them at a step."""

    def __init__(self, server, run, index: int) -> None:
        super().__init__(server, run, index)
        self.add_cop()
        color, root, sc = self.color, self.root, self.sc
        sc.add_line_segments(f"{root}/com_path", segments(com(run), 0.0), colors=color, thickness=3, thickness_units="screen")
        self.com = sc.add_icosphere(f"{root}/com", radius=0.03, color=(230, 30, 30))
        length, width = foot_size(run)
        self.feet = {side: sc.add_box(f"{root}/feet/{side}", color=color, dimensions=(length, width, 0.01))
                     for side in ("left", "right")}
        placements = {(round(f["position"][0], 4), round(f["position"][1], 4), round(f["yaw"], 4))
                      for s in run.states for f in s["feet"].values() if f["position"][2] <= 1e-6}
        for j, (x, y, yaw) in enumerate(sorted(placements)):
            sc.add_box(f"{root}/placements/{j}", color=color, dimensions=(length, width, 0.002), opacity=0.25,
                       position=(x, y, 0.001), wxyz=yaw_wxyz(yaw))
        self.support = sc.add_line_segments(f"{root}/support", loop(np.zeros((4, 2)), 0.003), colors=(30, 160, 60),
                                            thickness=3, thickness_units="screen")
        self.plan_cop = sc.add_line_segments(f"{root}/plan/cop", segments(np.zeros((2, 2)), 0.004), colors=(240, 160, 30),
                                             thickness=2, thickness_units="screen")
        self.plan_steps = [sc.add_box(f"{root}/plan/footsteps/{j}", color=(240, 160, 30), dimensions=(length, width, 0.004),
                                      opacity=0.6, visible=False) for j in range(_MAX_PLAN_STEPS)]
        # WPG v.03: the external force on the CoM, FORCE_SCALE m per N
        self.force = sc.add_line_segments(f"{root}/force", segments(np.zeros((2, 3)), 0.0), colors=(200, 0, 120),
                                          thickness=4, thickness_units="screen", visible="wrench" in run.states[0])

    def show(self, k: int) -> None:
        """Put the scene at step ``k`` of the run."""
        s, run = self.run.states[k], self.run
        self.show_cop(s)
        preview = run.preview(k)
        c = s["com"]["position"]
        self.com.position = tuple(c)
        self.label.position = (c[0], c[1], c[2] + 0.1)
        self.label.text = f"{run.name}: t = {s['t']:.2f} s, step {s['step']}, {s['support']['phase']}"
        for side, f in s["feet"].items():
            self.feet[side].position = (f["position"][0], f["position"][1], f["position"][2] + 0.005)
            self.feet[side].wxyz = yaw_wxyz(f["yaw"])
        if "wrench" in s:
            f = np.asarray(s["wrench"]["force"])
            self.force.points = segments(np.array([c, np.asarray(c) + FORCE_SCALE * f]), 0.0)
        sup = s["support"]
        self.support.points = loop(rectangle(sup["frame"]["position"], sup["frame"]["yaw"], sup["cop_lower"], sup["cop_upper"]), 0.003)
        if preview is not None:
            self.plan_cop.points = segments(np.array(preview["cop"]), 0.004)
            steps = preview["footsteps"]
            for j, box in enumerate(self.plan_steps):
                box.visible = j < len(steps)
                if j < len(steps):
                    box.position = (steps[j][0], steps[j][1], 0.002)
