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
  total) / runs: everything a run costs beyond its simulation (loading, Dask, the table);
  of it, Dask and the table = (that wall time - the runs' own ``wall_s``) / runs.

Usage: ``python benchmarks/bench_sweep.py [--spec SPEC] [--workers 2] [--repeat 3]`` (the best of ``--repeat``).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import pyarrow.parquet as pq

from humoto_cli.families import load_scenario
from humoto_cli.paths import resolve_spec
from humoto_cli.sim.run import simulate
from humoto_cli.sweep.plan import plan
from humoto_cli.sweep.runner import local_cluster, run_plan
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
    t0, cpu0 = time.perf_counter(), time.process_time()
    for r in the_plan.runs:
        t1 = time.perf_counter()
        scenario = load_scenario(resolve_spec(the_plan.source) or the_plan.source, list(r.overrides))
        t2 = time.perf_counter()
        simulate(scenario)
        load, sim = load + t2 - t1, sim + time.perf_counter() - t2
    return {"wall": time.perf_counter() - t0, "load": load, "simulate": sim, "cpu": time.process_time() - cpu0}


def _workers_cpu(c) -> float:
    return sum(c.run(time.process_time).values())


def timed_sweep(the_plan, c, out: Path) -> dict:
    """One sweep of the plan on the client ``c``: its wall time, the runs' own total, and the
    CPU time of the workers (every thread) and of this process (scheduler, client, table)."""
    workers0, driver0, t0 = _workers_cpu(c), time.process_time(), time.perf_counter()
    result = run_plan(the_plan, out, c)
    wall = time.perf_counter() - t0
    driver, workers = time.process_time() - driver0, _workers_cpu(c) - workers0
    assert result.ran == len(the_plan.runs), result
    return {"wall": wall, "in_runs": sum(pq.read_table(out, columns=["wall_s"]).column("wall_s").to_pylist()),
            "workers_cpu": workers, "driver_cpu": driver}


def best(measures: list[dict]) -> dict:
    return min(measures, key=lambda m: m["wall"])


def main() -> None:
    from distributed import Client

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", type=Path)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        spec = args.spec or Path(tmp) / "bench.yaml"
        if args.spec is None:
            spec.write_text(DEFAULT)
        the_plan = plan(*load_sweep(spec))
        n, out = len(the_plan.runs), Path(tmp) / "t.parquet"
        t0 = time.perf_counter()
        with local_cluster(args.workers) as many, Client(many) as c_many, local_cluster(1) as one, Client(one) as c_one:
            start = (time.perf_counter() - t0) / 2
            sequential(the_plan)  # warm-up: imports, caches
            cold_many, cold_one = timed_sweep(the_plan, c_many, out), timed_sweep(the_plan, c_one, out)
            seq, par, single = [], [], []
            for _ in range(args.repeat):  # interleaved: each sees the same load of the machine
                seq.append(sequential(the_plan))
                par.append(timed_sweep(the_plan, c_many, out))
                single.append(timed_sweep(the_plan, c_one, out))
    best_seq, best_par, best_one = best(seq), best(par), best(single)
    print(f"{n} runs of {the_plan.source}; best of {args.repeat}, interleaved; load average {os.getloadavg()[0]:.1f} "
          f"on {os.cpu_count()} cores (other processes take their share of the cores)")
    print(f"sequential loop: {best_seq['wall']:.2f} s (simulate {best_seq['simulate']:.2f} s, load {best_seq['load']:.2f} s; "
          f"{best_seq['simulate'] / n * 1e3:.1f} ms of simulation per run)")
    print(f"sweep, {args.workers} workers: {best_par['wall']:.2f} s: {best_seq['wall'] / best_par['wall']:.2f}x the sequential "
          f"loop (cold workers: {cold_many['wall']:.2f} s; a cluster starts in {start:.2f} s)")
    print(f"sweep, 1 worker: {best_one['wall']:.2f} s: overhead per run beyond its simulation "
          f"{(best_one['wall'] - best_seq['simulate']) / n * 1e3:.1f} ms, of which loading {best_seq['load'] / n * 1e3:.1f} ms "
          f"and Dask and the table {(best_one['wall'] - best_one['in_runs']) / n * 1e3:.1f} ms "
          f"(cold worker: {(cold_one['wall'] - best_seq['simulate']) / n * 1e3:.1f} ms)")
    # CPU time does not depend on what else the machine runs: the loop's against the sweep's
    loop_cpu = min(m["cpu"] for m in seq) / n
    workers_cpu, driver_cpu = (min(m[k] for m in par) / n for k in ("workers_cpu", "driver_cpu"))
    bound = min(args.workers, args.workers * loop_cpu / (workers_cpu + driver_cpu))
    print(f"CPU per run: the loop {loop_cpu * 1e3:.1f} ms; the sweep {workers_cpu * 1e3:.1f} ms on the workers (every "
          f"thread) + {driver_cpu * 1e3:.1f} ms here (scheduler, client, table): on {args.workers} free cores "
          f"{bound:.2f}x the loop")

if __name__ == "__main__":
    main()
