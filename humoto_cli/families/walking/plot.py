"""Walking's figure for ``hmt plot``: the plane (CoM and CoP paths, the feet where they stood)
and x / y of CoM and CoP over time with the support bounds (the world-axis extent of the
region that holds the CoP).  Several runs are overlaid."""

from __future__ import annotations

import numpy as np

from ...draw.geometry import rectangle
from .viewer import com, cop, foot_size


def support_extent(state: dict) -> tuple[np.ndarray, np.ndarray]:
    """The world-axis bounds ``[x, y]`` of the support rectangle of a walking state."""
    sup = state["support"]
    pts = rectangle(sup["frame"]["position"], sup["frame"]["yaw"], sup["cop_lower"], sup["cop_upper"])
    return pts.min(axis=0), pts.max(axis=0)


def _footprints(ax, run, color: str) -> None:
    """Every place a foot stood (foot-sized rectangles with its yaw)."""
    from matplotlib.patches import Polygon

    length, width = foot_size(run)
    seen = set()
    for s in run.states:
        for side, f in s["feet"].items():
            key = (side, round(f["position"][0], 4), round(f["position"][1], 4), round(f["yaw"], 4))
            if f["position"][2] > 1e-6 or key in seen:  # swinging, or drawn already
                continue
            seen.add(key)
            corners = rectangle(f["position"], f["yaw"], (-length / 2, -width / 2), (length / 2, width / 2))
            ax.add_patch(Polygon(corners, closed=True, fill=False, edgecolor=color, alpha=0.6, linewidth=0.8))


def plot(axes, runs: list, colors: tuple[str, ...]) -> None:
    plane, ax_x, ax_y = axes
    for i, run in enumerate(runs):
        col = colors[i % len(colors)]
        c, z, t = com(run), cop(run), run.t
        label = run.name if len(runs) > 1 else ""
        plane.plot(c[:, 0], c[:, 1], color=col, label=f"CoM {label}".strip())
        plane.plot(z[:, 0], z[:, 1], color=col, linestyle="--", linewidth=0.9, label=f"CoP {label}".strip())
        _footprints(plane, run, col)
        ext = [support_extent(s) for s in run.states]
        lo, hi = np.array([e[0] for e in ext]), np.array([e[1] for e in ext])
        for ax, a, name in ((ax_x, 0, "x"), (ax_y, 1, "y")):
            ax.fill_between(t, lo[:, a], hi[:, a], step="post", color=col, alpha=0.12, label="support" if i == 0 else None)
            ax.plot(t, c[:, a], color=col, label=f"CoM {name}")
            ax.plot(t, z[:, a], color=col, linestyle="--", linewidth=0.9, label=f"CoP {name}")
            ax.set_ylabel(f"{name} (m)")
    ax_x.set_title("x over time")
    ax_y.set_title("y over time")
