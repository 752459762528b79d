"""Running a sweep's plan on Dask (``dask.distributed``): a local cluster of worker
processes by default, or an existing scheduler given by address (a SLURM or Kubernetes
cluster).  Each run is one task (:func:`~humoto_cli.sweep.run.run_one`, imported once per
worker); rows are collected as they finish and the table is rewritten atomically every few
seconds and at the end, also when the sweep is interrupted (Ctrl-C): it then holds every
finished run, and ``resume`` skips them next time."""

from __future__ import annotations

import logging
import os
import signal
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator

from distributed import Client, LocalCluster, WorkerPlugin, as_completed

from .plan import Combination, Plan
from .run import run_one
from .table import SweepError, finished_rows, schema, write

#: seconds between two writes of the table while the sweep runs
FLUSH_S = 5.0
#: seconds to wait for the scheduler given by address
CONNECT_S = 10.0


class ClusterError(SweepError):
    """The scheduler cannot be reached, or its workers cannot run hmt."""


@dataclass
class SweepResult:
    output: Path
    total: int  # runs in the plan
    skipped: int  # already in the table (resume)
    ran: int = 0
    outcomes: dict[str, int] = field(default_factory=dict)  # over the whole table
    wall_s: float = 0.0

    def to_json(self) -> dict:
        return {"output": str(self.output), "runs": self.total, "skipped": self.skipped, "ran": self.ran,
                "outcomes": self.outcomes, "wall_s": self.wall_s}


@contextmanager
def client(workers: int | None = None, scheduler: str | None = None) -> Iterator:
    """A Dask client of the scheduler at ``scheduler``, or of a :func:`local_cluster` of
    ``workers`` processes (default: the cores), closed on exit."""
    if scheduler is not None:
        try:
            c = Client(scheduler, timeout=CONNECT_S)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ClusterError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        try:
            yield c
        finally:
            c.close()
        return
    with local_cluster(workers or os.cpu_count() or 1) as cluster, Client(cluster) as c:
        c.register_plugin(_IgnoreInterrupts())
        yield c


@contextmanager
def local_cluster(workers: int) -> Iterator[LocalCluster]:
    """A cluster of ``workers`` processes on this machine, one thread each (a run holds the
    GIL); its dashboard, if bokeh is installed, on a free port."""
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.CRITICAL) as cluster:
        yield cluster


class _IgnoreInterrupts(WorkerPlugin):
    """A worker plugin: the local workers ignore Ctrl-C (it reaches the terminal's whole process
    group), the driver alone handles it and closes them."""

    name = "hmt-ignore-interrupts"

    def setup(self, worker) -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _check_workers(c) -> None:
    """Every connected worker imports hmt (a cluster's workers need it installed)."""
    import importlib

    try:
        c.run(importlib.import_module, "humoto_cli.sweep.run")
    except ImportError as exc:
        raise ClusterError(f"the Dask workers cannot import hmt ({exc}): install hmt where the workers run") from None


def _failed(exc: BaseException) -> dict:
    """The row of a run whose task failed outside the run (a worker that died)."""
    return {"outcome": "error", "message": f"the task failed: {type(exc).__name__}: {exc}"}


def run_plan(plan: Plan, output: Path, c, resume: bool = False,
             on_row: Callable[[int, int], None] | None = None) -> SweepResult:
    """Run every combination of ``plan`` not yet in ``output`` (with ``resume``) on the
    client ``c``; ``on_row(done, total)`` after each finished run.  Raises what interrupts it
    (KeyboardInterrupt) after writing the finished runs."""
    t0 = time.perf_counter()
    table_schema = schema(plan)
    rows = finished_rows(output, table_schema) if resume and output.is_file() else []
    done = {plan.identity(r) for r in rows}
    todo = [r for r in plan.runs if plan.key(r) not in done]
    result = SweepResult(output, len(plan.runs), len(plan.runs) - len(todo))
    if todo:
        _check_workers(c)
    futures = {c.submit(run_one, plan.source, list(r.overrides), key=f"hmt-run-{r.index}-{os.getpid()}-{t0}", pure=False): r
               for r in todo}
    last = time.monotonic()
    try:
        for future in as_completed(futures):
            combo = futures.pop(future)
            try:
                row = future.result()
            except Exception as exc:  # noqa: BLE001 - recorded; the sweep goes on
                row = _failed(exc)
            rows.append(_row(combo, row, plan))
            result.ran += 1
            if on_row is not None:
                on_row(result.skipped + result.ran, result.total)
            if time.monotonic() - last > FLUSH_S:
                write(output, _ordered(rows, plan), table_schema)
                last = time.monotonic()
    finally:
        if futures:
            c.cancel(list(futures))
        write(output, _ordered(rows, plan), table_schema)
        result.outcomes = _count(r["outcome"] for r in rows)
        result.wall_s = time.perf_counter() - t0
    return result


def _row(combo: Combination, row: dict, plan: Plan) -> dict:
    return {**combo.values, **{k: row.get(k) for k in ("outcome", *plan.metrics, "message", "wall_s")}, "seed": combo.seed}


def _ordered(rows: list[dict], plan: Plan) -> list[dict]:
    """The rows in the plan's order (rows of runs no longer in the plan last)."""
    order = {plan.key(r): r.index for r in plan.runs}
    return sorted(rows, key=lambda row: order.get(plan.identity(row), len(order)))


def _count(outcomes) -> dict[str, int]:
    counts: dict[str, int] = {}
    for o in outcomes:
        counts[o] = counts.get(o, 0) + 1
    return dict(sorted(counts.items()))
