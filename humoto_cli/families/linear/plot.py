"""A linear run over time: every named signal (states, controls, outputs), one series per
component, labelled by the component names the spec gave (``position.x``) or by index
(``velocity[1]``; a one-row signal by its name); the viewer's plots, ``hmt plot`` and the status line."""

from __future__ import annotations

import itertools
import json

import numpy as np

from .scene import path, position
from .system import KINDS


def _labels(run, kind: str, name: str, size: int) -> list[str]:
    comps = json.loads(run.metadata.get("hmt", {}).get("signals", "{}")).get(kind, {}).get(name) or []
    if len(comps) == size:
        return [f"{name}.{c}" for c in comps]
    return [name] if size == 1 else [f"{name}[{i}]" for i in range(size)]


def signals(run, kind: str) -> dict[str, dict[str, np.ndarray]]:
    """Name -> {label: values over the run's steps} of the signals of ``kind``."""
    out = {}
    for name in run.states[0][kind]:
        values = np.array([s[kind][name] for s in run.states], dtype=float)
        out[name] = dict(zip(_labels(run, kind, name, values.shape[1]), values.T))
    return out


def timeseries(run) -> dict[str, dict[str, np.ndarray]]:
    """The viewer's plots: one per named signal, titled ``name (kind)``."""
    return {f"{name} ({kind[:-1]})": series for kind in KINDS for name, series in signals(run, kind).items()}


def status_text(state: dict) -> str:
    p = position(state)
    return "" if p is None else "position ({:.2f}, {:.2f}, {:.2f}) m".format(*p)


def plot(axes, runs: list, colors: tuple[str, ...]) -> None:
    """The plane: the path of the position if the system names one, else the first two
    state components against each other (a phase portrait); over time the states and
    outputs, then the controls."""
    plane, ax_x, ax_u = axes
    planar = path(runs[0]) is not None
    for i, run in enumerate(runs):
        col, suffix = colors[i % len(colors)], f" {run.name}" if len(runs) > 1 else ""
        if planar:
            p = path(run)
            plane.plot(p[:, 0], p[:, 1], color=col, label=f"position{suffix}")
        else:
            states = [(label, values) for series in signals(run, "states").values() for label, values in series.items()]
            (lx, x), (ly, y) = states[0], states[1 % len(states)]
            plane.plot(x, y, color=col, label=f"{lx} – {ly}{suffix}")
            plane.set(xlabel=lx, ylabel=ly)
        for ax, kinds in ((ax_x, ("states", "outputs")), (ax_u, ("controls",))):
            styles = itertools.cycle(["-", "--", ":", "-."])
            for kind in kinds:
                for series in signals(run, kind).values():
                    for label, values in series.items():
                        ax.plot(run.t, values, color=col, linestyle=next(styles), linewidth=1.0, label=f"{label}{suffix}")
    if planar:
        plane.set_aspect("equal", adjustable="datalim")
        plane.set(xlabel="x (m)", ylabel="y (m)")
    plane.set_title("position (world)" if planar else "state space")
    ax_x.set(xlabel="t (s)", title="states and outputs")
    ax_u.set(xlabel="t (s)", title="controls")
