"""Timing closed-loop runs for the benchmarks: per control step ``step`` (forming, solving,
advancing) and ``solve`` (the backend calls alone), medians over ``repeat`` runs, or per step
the minimum over runs.

The runs' sink (:class:`Timings`) keeps a step's times and drops its record, as ``hmt
simulate`` without a log does: a sink that kept every record (:class:`~humoto_cli.sim.loop.
Collect`) would make every step allocate fresh memory and measure the benchmark's own
bookkeeping (about 17 µs of Pepper's step, 7 % of it)."""

from __future__ import annotations

import statistics
import time

import numpy as np

from humoto_cli.core.hierarchy import Status
from humoto_cli.sim.loop import run


class Timings:
    """A sink that keeps, per control step, its time, the backend's time inside it (s), the
    backend's iterations and whether the solve was certified (status ``optimal``), and
    nothing else of the record."""

    def __init__(self) -> None:
        self.step_s: list[float] = []
        self.backend_s: list[float] = []
        self.iterations: list[int] = []
        self.certified: list[bool] = []

    def step(self, record) -> None:
        self.step_s.append(record.step_s)
        self.backend_s.append(record.solution.backend_time_s)
        self.iterations.append(record.solution.iterations)
        self.certified.append(record.solution.status is Status.OPTIMAL)

    def finish(self, last, outcome) -> None:
        pass


def step_times(scenario, repeat: int) -> dict:
    step, solve, wall, iterations, statuses = [], [], [], [], set()
    for _ in range(repeat):
        keep = Timings()
        t0 = time.perf_counter()
        statuses.add(run(scenario, [keep]).status.value)
        wall.append(time.perf_counter() - t0)
        step += keep.step_s
        solve += keep.backend_s
        iterations += keep.iterations
    return {"steps": len(keep.step_s), "status": "/".join(sorted(statuses)), "step_median": statistics.median(step),
            "step_max": max(step), "solve_median": statistics.median(solve), "run": statistics.median(wall),
            "iterations": statistics.mean(iterations)}


def per_step_minima(scenario, repeat: int) -> tuple[np.ndarray, np.ndarray]:
    """Per control step, the minimum over ``repeat`` runs (after one warm-up run) of the step
    time and of the backend time inside it (seconds)."""
    runs = []
    for _ in range(repeat + 1):
        keep = Timings()
        run(scenario, [keep])
        runs.append(list(zip(keep.step_s, keep.backend_s)))
    times = np.array(runs[1:])
    return times[:, :, 0].min(axis=0), times[:, :, 1].min(axis=0)
