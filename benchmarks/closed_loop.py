"""Timing closed-loop runs for the benchmarks: per control step ``step`` (forming, solving,
advancing) and ``solve`` (the backend calls alone), medians over ``repeat`` runs."""

from __future__ import annotations

import statistics
import time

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
