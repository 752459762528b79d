"""Timing closed-loop runs for the benchmarks: per control step ``step`` (forming, solving,
advancing) and ``solve`` (the backend calls alone), medians over ``repeat`` runs, or per step
the minimum over runs."""

from __future__ import annotations

import statistics
import time

import numpy as np

from humoto_cli.sim.loop import Collect, run


def step_times(scenario, repeat: int) -> dict:
    step, solve, wall, iterations, statuses = [], [], [], [], set()
    for _ in range(repeat):
        keep = Collect()
        t0 = time.perf_counter()
        statuses.add(run(scenario, [keep]).status.value)
        wall.append(time.perf_counter() - t0)
        step += [r.step_s for r in keep.records]
        solve += [r.solution.backend_time_s for r in keep.records]
        iterations += [r.solution.iterations for r in keep.records]
    return {"steps": len(keep.records), "status": "/".join(sorted(statuses)), "step_median": statistics.median(step),
            "step_max": max(step), "solve_median": statistics.median(solve), "run": statistics.median(wall),
            "iterations": statistics.mean(iterations)}


def per_step_minima(scenario, repeat: int) -> tuple[np.ndarray, np.ndarray]:
    """Per control step, the minimum over ``repeat`` runs (after one warm-up run) of the step
    time and of the backend time inside it (seconds)."""
    runs = []
    for _ in range(repeat + 1):
        keep = Collect()
        run(scenario, [keep])
        runs.append([(r.step_s, r.solution.backend_time_s) for r in keep.records])
    times = np.array(runs[1:])
    return times[:, :, 0].min(axis=0), times[:, :, 1].min(axis=0)
