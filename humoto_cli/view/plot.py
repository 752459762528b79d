"""``hmt plot``: static figures of runs for papers and the README (matplotlib, no display):
three panels, the plane and two over time, drawn by the runs' family
(:meth:`~humoto_cli.families.base.Family.plot`); several runs of one family are overlaid.
The Parquet table of a sweep is drawn by :mod:`humoto_cli.sweep.plot` instead.
"""

from __future__ import annotations

import os
from pathlib import Path

from .runs import Run

COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:brown")


def figure(runs: list[Run]):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    plane, ax_x, ax_y = axes
    runs[0].owner.plot(axes, runs, COLORS)
    plane.set_aspect("equal", adjustable="datalim")
    plane.set_xlabel("x (m)")
    plane.set_ylabel("y (m)")
    plane.set_title("plane (world)")
    for ax in (ax_x, ax_y):
        ax.set_xlabel("t (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(", ".join(f"{r.name} ({r.ending}, {r.steps} steps)" for r in runs), fontsize=10)
    return fig


def write_study_figure(table: Path, output: Path, choice) -> Path:
    """Draw the sweep table ``table`` as ``choice`` (a :class:`humoto_cli.sweep.plot.Choice`)
    to ``output``, atomically."""
    from ..sweep.plot import figure as study_figure

    return _save(study_figure(table, choice), output)


def write_figure(runs: list[Run], output: Path) -> Path:
    """Draw ``runs`` to ``output`` (PNG, PDF or SVG by its suffix), atomically."""
    return _save(figure(runs), output)


def _save(fig, output: Path) -> Path:
    tmp = output.with_name(f".{output.name}.{os.getpid()}.partial{output.suffix}")
    try:
        fig.savefig(tmp, dpi=130)
        os.replace(tmp, output)
    finally:
        tmp.unlink(missing_ok=True)
        import matplotlib.pyplot as plt

        plt.close(fig)
    return output
