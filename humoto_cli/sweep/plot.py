"""Figures of a study (the table of ``hmt sweep``): a metric, or the outcome as the success
rate (the share of runs ``completed``), over one parameter (lines, one per value of a
second) or over two (a heat map), with one panel per value of a further parameter.  Runs
that share the plotted coordinates (Monte-Carlo samples, parameters not shown) are averaged.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .table import SweepError, read

SUCCESS = "completed"


@dataclass(frozen=True)
class Choice:
    """What a figure shows: ``metric`` (or ``outcome``) over ``x`` (and ``y``: a heat map),
    one line per value of ``lines``, one panel per value of ``facet``."""

    metric: str = "outcome"
    x: str | None = None
    y: str | None = None
    lines: str | None = None
    facet: str | None = None


def resolve(choice: Choice, description: dict, varying: list[str]) -> Choice:
    """The choice with its defaults among the ``varying`` parameters (the swept ones with more
    than one value; Monte-Carlo samples are averaged unless a sampled key is chosen): x the
    first; with two or more and no ``lines``, a heat map over the first two, panels by the
    third; checked against the table's columns (raises :class:`SweepError`)."""
    params = description["parameters"] + description["sampled"]
    metrics = ["outcome"] + description["metrics"]
    if choice.metric not in metrics:
        raise SweepError(f"--metric {choice.metric}: not a column of this table (metrics: {', '.join(metrics)})")
    for option in ("x", "y", "lines", "facet"):
        name = getattr(choice, option)
        if name is not None and name not in params:
            raise SweepError(f"--{option} {name}: not a parameter of this table (parameters: {', '.join(params)})")
    if choice.y is not None and choice.lines is not None:
        raise SweepError("--y (a heat map) and --lines (lines) exclude each other")
    taken = (choice.y, choice.lines, choice.facet)
    x = choice.x or next((p for p in varying if p not in taken), params[0])
    rest = [p for p in varying if p not in (x, choice.y, choice.lines, choice.facet)]
    y = choice.y if choice.y is not None or choice.lines is not None else (rest.pop(0) if rest else None)
    facet = choice.facet if choice.facet is not None else (rest.pop(0) if rest and y is not None else None)
    used = [x, y, choice.lines, facet]
    named = [n for n in used if n is not None]
    if len(set(named)) < len(named):
        raise SweepError(f"a parameter is used twice in the figure ({', '.join(named)})")
    return Choice(choice.metric, x, y, choice.lines, facet)


def _levels(column: np.ndarray) -> list:
    """The distinct values of a column, sorted."""
    return sorted(set(column.tolist()), key=lambda v: (isinstance(v, str), v))


def _values(columns: dict, metric: str) -> np.ndarray:
    if metric == "outcome":
        return np.array([o == SUCCESS for o in columns["outcome"]], dtype=float)
    return np.array([np.nan if v is None else v for v in columns[metric]], dtype=float)


def _mean(values: np.ndarray, mask: np.ndarray) -> float:
    chosen = values[mask]
    chosen = chosen[np.isfinite(chosen)]
    return float(chosen.mean()) if len(chosen) else np.nan


def _label(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def figure(path: Path, choice: Choice):
    """The matplotlib figure of the table at ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table, description = read(path)
    if table.num_rows == 0:
        raise SweepError(f"{path}: the table has no runs")
    columns = {name: np.array(table.column(name).to_pylist(), dtype=object) for name in table.schema.names}
    varying = [p for p in description["parameters"] if len(_levels(columns[p])) > 1] or description["sampled"][:1]
    choice = resolve(choice, description, varying)
    values = _values(columns, choice.metric)
    facets = _levels(columns[choice.facet]) if choice.facet else [None]
    fig, axes = plt.subplots(1, len(facets), figsize=(5.2 * len(facets) + 1.2, 4.4), squeeze=False, constrained_layout=True)
    what = "success rate" if choice.metric == "outcome" else choice.metric
    finite = values[np.isfinite(values)]
    limits = (0.0, 1.0) if choice.metric == "outcome" or not len(finite) else (finite.min(), finite.max())
    for ax, level in zip(axes[0], facets):
        mask = np.ones(len(values), bool) if level is None else columns[choice.facet] == level
        if choice.y is None:
            _lines(ax, columns, values, mask, choice)
            ax.set_ylabel(what)
        else:
            image = _heat_map(ax, columns, values, mask, choice, limits)
        ax.set_xlabel(choice.x)
        if level is not None:
            ax.set_title(f"{choice.facet} = {_label(level)}", fontsize=10)
    if choice.y is not None:
        fig.colorbar(image, ax=axes[0].tolist(), label=what)
    fig.suptitle(f"{description['name']}: {what} ({table.num_rows} runs of {description['scenario']})", fontsize=11)
    return fig


def _lines(ax, columns: dict, values: np.ndarray, mask: np.ndarray, choice: Choice) -> None:
    xs = _levels(columns[choice.x][mask])
    numeric = all(isinstance(v, (int, float)) for v in xs)
    positions = xs if numeric else list(range(len(xs)))
    for level in _levels(columns[choice.lines][mask]) if choice.lines else [None]:
        sub = mask if level is None else mask & (columns[choice.lines] == level)
        ys = [_mean(values, sub & (columns[choice.x] == v)) for v in xs]
        ax.plot(positions, ys, marker="o", label=None if level is None else f"{choice.lines} = {_label(level)}")
    if not numeric:
        ax.set_xticks(positions, [_label(v) for v in xs])
    if choice.metric == "outcome":
        ax.set_ylim(-0.05, 1.05)
    if choice.lines:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)


def _heat_map(ax, columns: dict, values: np.ndarray, mask: np.ndarray, choice: Choice, limits: tuple[float, float]):
    xs, ys = _levels(columns[choice.x][mask]), _levels(columns[choice.y][mask])
    grid = np.full((len(ys), len(xs)), np.nan)
    for i, yv in enumerate(ys):
        for j, xv in enumerate(xs):
            grid[i, j] = _mean(values, mask & (columns[choice.x] == xv) & (columns[choice.y] == yv))
    outcome = choice.metric == "outcome"
    image = ax.imshow(grid, origin="lower", aspect="auto", cmap="RdYlGn" if outcome else "viridis",
                      vmin=limits[0], vmax=limits[1], interpolation="nearest")
    if outcome and grid.size <= 900:
        letters = set()
        for i, yv in enumerate(ys):
            for j, xv in enumerate(xs):
                cell = set(columns["outcome"][mask & (columns[choice.x] == xv) & (columns[choice.y] == yv)].tolist())
                if cell == {SUCCESS} or not cell:
                    continue
                if len(cell) == 1:
                    letters |= cell
                ax.text(j, i, next(iter(cell))[0].upper() if len(cell) == 1 else f"{grid[i, j]:.0%}", ha="center",
                        va="center", fontsize=7)
        if letters:
            ax.text(1.0, -0.2, ", ".join(f"{o[0].upper()} {o}" for o in sorted(letters)), transform=ax.transAxes,
                    ha="right", va="top", fontsize=7)
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs], rotation=45 if len(xs) > 6 else 0, fontsize=8)
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys], fontsize=8)
    ax.set_ylabel(choice.y)
    return image
