"""Pepper's figure for ``hmt plot``: the plane (base, body and CoP paths), CoP − base over time
with the square's bounds, and the wheel speeds (saturated samples marked).  Several runs are
overlaid."""

from __future__ import annotations

import numpy as np

from .viewer import base, body, cop, cop_half_side


def plot(axes, runs: list, colors: tuple[str, ...]) -> None:
    plane, ax_x, ax_y = axes
    for i, run in enumerate(runs):
        col = colors[i % len(colors)]
        b, d, z, t = base(run), body(run), cop(run), run.t
        label = run.name if len(runs) > 1 else ""
        plane.plot(b[:, 0], b[:, 1], color=col, label=f"base {label}".strip())
        plane.plot(d[:, 0], d[:, 1], color=col, linestyle=":", label=f"body {label}".strip())
        plane.plot(z[:, 0], z[:, 1], color=col, linestyle="--", linewidth=0.9, label=f"CoP {label}".strip())
        offset = z - b[:, :2]
        ax_x.plot(t, offset[:, 0], color=col, label="CoP − base x")
        ax_x.plot(t, offset[:, 1], color=col, linestyle="--", label="CoP − base y")
        meta = run.metadata.get("hmt", {})
        h = cop_half_side(run)
        if h is not None and i == 0:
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
    ax_x.set_title("CoP relative to the base")
    ax_y.set_title("wheels")
