"""Throughput of ``hmt sweep`` on Dask against a sequential loop over the same runs, and the
overhead per run beyond its simulation.

The runs: a sweep spec (default: ``wpg04/walk_forward`` over 12 gains of ``cop_position``
times the two WPG v.04 controllers, 24 runs of 74 control steps).  Measured in one process:

* ``sequential``: a loop that loads and simulates every run (imports warm), with the time of
  the simulations alone (``simulate``) and of the loading (``load_scenario``);
* ``sweep``: :func:`~humoto_cli.sweep.runner.run_plan` on a local cluster of ``--workers``
  processes, the table written; the cluster's start is printed apart, and so is the first
  sweep on it (cold workers, each importing hmt at its first run) from the best of
  ``--repeat`` more (warm workers, as in a long sweep);
* the overhead per run = (the sweep's wall time on a one-worker cluster - the simulations'
  total) / runs: everything a run costs beyond its simulation (loading, Dask, the table).

Usage: ``python benchmarks/bench_sweep.py [--spec SPEC] [--workers 2] [--repeat 3]`` (the best of ``--repeat``).
"""

from __future__ import annotations

import argparse
import logging
import tempfile
import time
from pathlib import Path

from humoto_cli.families import load_scenario
from humoto_cli.paths import resolve_spec
from humoto_cli.sim.run import simulate
from humoto_cli.sweep.plan import plan
from humoto_cli.sweep.runner import run_plan
from humoto_cli.sweep.spec import load_sweep

DEFAULT = """\
kind: sweep
name: bench
scenario: wpg04/walk_forward
parameters:
  controller.tasks.cop_position.gain: {linspace: [8, 16, 12]}
  controller: [wpg04/controller, wpg04/controller_fixed_footsteps]
metrics: [steps]
"""


def sequential(the_plan) -> dict:
    load = sim = 0.0
    t0 = time.perf_counter()
    for r in the_plan.runs:
        t1 = time.perf_counter()
        scenario = load_scenario(resolve_spec(the_plan.source) or the_plan.source, list(r.overrides))
        t2 = time.perf_counter()
        simulate(scenario)
        load, sim = load + t2 - t1, sim + time.perf_counter() - t2
    return {"wall": time.perf_counter() - t0, "load": load, "simulate": sim}


def on_cluster(the_plan, workers: int, out: Path, repeat: int) -> dict:
    """On a local cluster of ``workers`` processes: its start, the first sweep (cold workers:
    each imports hmt at its first run) and the best of ``repeat`` more (warm workers)."""
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as c:
        started = time.perf_counter() - t0
        walls = []
        for _ in range(1 + repeat):
            t1 = time.perf_counter()
            result = run_plan(the_plan, out, c)
            walls.append(time.perf_counter() - t1)
            assert result.ran == len(the_plan.runs), result
    return {"start": started, "cold": walls[0], "warm": min(walls[1:])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", type=Path)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        spec = args.spec or Path(tmp) / "bench.yaml"
        if args.spec is None:
            spec.write_text(DEFAULT)
        the_plan = plan(*load_sweep(spec))
        n = len(the_plan.runs)
        sequential(the_plan)  # warm-up: imports, caches
        seq = min((sequential(the_plan) for _ in range(args.repeat)), key=lambda m: m["wall"])
        par = on_cluster(the_plan, args.workers, Path(tmp) / "t.parquet", args.repeat)
        one = on_cluster(the_plan, 1, Path(tmp) / "t.parquet", args.repeat)
    print(f"{n} runs of {the_plan.source}; best of {args.repeat}")
    print(f"sequential loop: {seq['wall']:.2f} s (simulate {seq['simulate']:.2f} s, load {seq['load']:.2f} s; "
          f"{seq['simulate'] / n * 1e3:.1f} ms of simulation per run)")
    print(f"sweep, {args.workers} workers: {par['warm']:.2f} s: {seq['wall'] / par['warm']:.2f}x the sequential loop "
          f"(cold workers: {par['cold']:.2f} s, {seq['wall'] / par['cold']:.2f}x; cluster start {par['start']:.2f} s)")
    print(f"sweep, 1 worker: {one['warm']:.2f} s: overhead per run beyond its simulation "
          f"{(one['warm'] - seq['simulate']) / n * 1e3:.1f} ms, of which loading {seq['load'] / n * 1e3:.1f} ms "
          f"(cold worker: {(one['cold'] - seq['simulate']) / n * 1e3:.1f} ms)")


if __name__ == "__main__":
    main()
