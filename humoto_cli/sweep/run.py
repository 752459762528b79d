"""One run of a sweep, as a worker does it: load the scenario with the run's overrides,
simulate it, and return its row (:func:`~humoto_cli.sim.outcome.run_outcome`: the outcome
and the metrics of ``hmt simulate --json``).  A run never raises: what goes wrong becomes
``outcome: error`` and its message."""

from __future__ import annotations

import time

from ..errors import SpecError
from ..sim.outcome import KEYS, run_outcome

#: the metrics a run reports (its other keys are ``outcome`` and ``message``), and those of
#: them that are whole numbers (Parquet int64; the others float64)
METRICS = tuple(k for k in KEYS if k not in ("outcome", "message"))
INTEGER_METRICS = ("outcome_step", "steps")


def run_one(source: str, overrides: list[str]) -> dict:
    """The row of one run: ``outcome``, every metric (None where the run has none),
    ``message`` and ``wall_s`` (load and simulation, seconds)."""
    t0 = time.perf_counter()
    try:
        result = run_outcome(source, overrides)
    except SpecError as exc:
        result = {"outcome": "error", "message": "\n".join(str(d) for d in exc.diagnostics)}
    except Exception as exc:  # noqa: BLE001 - one failing run is recorded, the sweep goes on
        result = {"outcome": "error", "message": f"{type(exc).__name__}: {exc}"}
    row = {"outcome": result["outcome"], **{m: result.get(m) for m in METRICS}, "message": result.get("message") or ""}
    row["wall_s"] = time.perf_counter() - t0
    return row
