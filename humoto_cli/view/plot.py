"""``hmt plot``: static figures of runs for papers and the README (matplotlib, no display).

Walking: the plane (CoM and CoP paths, the feet where they stood) and x / y of CoM and CoP
over time with the support bounds (the world-axis extent of the region that holds the CoP).
Pepper: the plane (base, body and CoP paths) and CoP − base over time with the square's bounds,
and the wheel speeds (saturated samples marked).  Several runs are overlaid.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .runs import Run

COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:brown")


def support_extent(state: dict) -> tuple[np.ndarray, np.ndarray]:
    """The world-axis bounds ``[x, y]`` of the support rectangle of a walking state."""
    sup = state["support"]
    (px, py), yaw = sup["frame"]["position"], sup["frame"]["yaw"]
    lo, hi = sup["cop_lower"], sup["cop_upper"]
    c, s = math.cos(yaw), math.sin(yaw)
    pts = np.array([[px + c * x - s * y, py + s * x + c * y] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    return pts.min(axis=0), pts.max(axis=0)


def _footprints(ax, run: Run, color: str) -> None:
    """Every place a foot stood (foot-sized rectangles with its yaw)."""
    import json

    from matplotlib.patches import Polygon

    length, width = json.loads(run.metadata.get("hmt", {}).get("foot_size", "[0.1372, 0.058]"))
    seen = set()
    for s in run.states:
        for side, f in s["feet"].items():
            key = (side, round(f["position"][0], 4), round(f["position"][1], 4), round(f["yaw"], 4))
            if f["position"][2] > 1e-6 or key in seen:  # swinging, or drawn already
                continue
            seen.add(key)
            c, si = math.cos(f["yaw"]), math.sin(f["yaw"])
            corners = [(f["position"][0] + c * x - si * y, f["position"][1] + si * x + c * y)
                       for x, y in ((-length / 2, -width / 2), (length / 2, -width / 2), (length / 2, width / 2), (-length / 2, width / 2))]
            ax.add_patch(Polygon(corners, closed=True, fill=False, edgecolor=color, alpha=0.6, linewidth=0.8))


def figure(runs: list[Run]):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    family = runs[0].family
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    plane, ax_x, ax_y = axes
    for i, run in enumerate(runs):
        col = COLORS[i % len(COLORS)]
        cop, t = run.cop(), run.t
        label = run.name if len(runs) > 1 else ""
        if family == "walking":
            com = run.mass_position()
            plane.plot(com[:, 0], com[:, 1], color=col, label=f"CoM {label}".strip())
            plane.plot(cop[:, 0], cop[:, 1], color=col, linestyle="--", linewidth=0.9, label=f"CoP {label}".strip())
            _footprints(plane, run, col)
            ext = [support_extent(s) for s in run.states]
            lo, hi = np.array([e[0] for e in ext]), np.array([e[1] for e in ext])
            for ax, a, name in ((ax_x, 0, "x"), (ax_y, 1, "y")):
                ax.fill_between(t, lo[:, a], hi[:, a], step="post", color=col, alpha=0.12, label="support" if i == 0 else None)
                ax.plot(t, com[:, a], color=col, label=f"CoM {name}")
                ax.plot(t, cop[:, a], color=col, linestyle="--", linewidth=0.9, label=f"CoP {name}")
                ax.set_ylabel(f"{name} (m)")
        else:
            base, body = run.base(), run.mass_position()
            plane.plot(base[:, 0], base[:, 1], color=col, label=f"base {label}".strip())
            plane.plot(body[:, 0], body[:, 1], color=col, linestyle=":", label=f"body {label}".strip())
            plane.plot(cop[:, 0], cop[:, 1], color=col, linestyle="--", linewidth=0.9, label=f"CoP {label}".strip())
            offset = cop - base[:, :2]
            ax_x.plot(t, offset[:, 0], color=col, label="CoP − base x")
            ax_x.plot(t, offset[:, 1], color=col, linestyle="--", label="CoP − base y")
            meta = run.metadata.get("hmt", {})
            if "cop_half_side" in meta and i == 0:
                h = float(meta["cop_half_side"])
                ax_x.axhspan(-h, h, color="tab:green", alpha=0.08, label="support square ±r/√2")
            ax_x.set_ylabel("m")
            wheels = np.array([s["wheels"]["velocity"] for s in run.states])
            sat = np.array([s["wheels"]["saturated"] for s in run.states])
            for w in range(wheels.shape[1]):
                ax_y.plot(t, wheels[:, w], color=col, linestyle=("-", "--", ":")[w % 3], label=f"wheel {w}")
                ax_y.plot(t[sat[:, w]], wheels[sat[:, w], w], "x", color="black", markersize=3)
            if "max_wheel_velocity" in meta and i == 0:
                for sign in (-1, 1):
                    ax_y.axhline(sign * float(meta["max_wheel_velocity"]), color="black", linewidth=0.8, linestyle="-.")
            ax_y.set_ylabel("wheel speed (rad/s), × saturated, -· limit")
    plane.set_aspect("equal", adjustable="datalim")
    plane.set_xlabel("x (m)")
    plane.set_ylabel("y (m)")
    plane.set_title("plane (world)")
    for ax in (ax_x, ax_y):
        ax.set_xlabel("t (s)")
    ax_x.set_title("x over time" if family == "walking" else "CoP relative to the base")
    ax_y.set_title("y over time" if family == "walking" else "wheels")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(", ".join(f"{r.name} ({r.status}, {r.steps} steps)" for r in runs), fontsize=10)
    return fig


def write_figure(runs: list[Run], output: Path) -> Path:
    """Draw ``runs`` to ``output`` (PNG, PDF or SVG by its suffix), atomically."""
    fig = figure(runs)
    tmp = output.with_name(f".{output.name}.{os.getpid()}.partial{output.suffix}")
    try:
        fig.savefig(tmp, dpi=130)
        os.replace(tmp, output)
    finally:
        tmp.unlink(missing_ok=True)
        import matplotlib.pyplot as plt

        plt.close(fig)
    return output
