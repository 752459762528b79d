"""One run of a sweep, as a worker does it: load the scenario with the run's overrides,
simulate it, and return its row (the outcome and the metrics of ``hmt simulate --json``).
A run never raises: what goes wrong becomes ``outcome: error`` and its message."""

from __future__ import annotations

import time

#: the metrics a run reports, and their Parquet types (float64 unless named here)
METRICS = ("outcome_t", "outcome_step", "max_cop_margin", "max_capture_point_error", "tracking_rms", "steps",
           "step_median_s")
INTEGER_METRICS = ("outcome_step", "steps")


def _outcome(source: str, overrides: list[str]) -> dict:
    """The flat outcome of one simulation (what ``hmt simulate ... --json`` reports)."""
    from ..families import load_scenario
    from ..paths import resolve_spec
    from ..sim.run import simulate

    scenario = load_scenario(resolve_spec(source) or source, overrides)
    summary = simulate(scenario).summary(scenario.name)
    outcome = "completed" if summary["status"] == "optimal" else summary["status"]
    return {"outcome": outcome, "steps": summary["steps"], "step_median_s": summary["timing"]["step_median_s"],
            "message": summary["message"]}


def run_one(source: str, overrides: list[str]) -> dict:
    """The row of one run: ``outcome``, every metric (None where the run has none),
    ``message`` and ``wall_s`` (load and simulation, seconds)."""
    from ..errors import SpecError

    t0 = time.perf_counter()
    try:
        result = _outcome(source, overrides)
    except SpecError as exc:
        result = {"outcome": "error", "message": "\n".join(str(d) for d in exc.diagnostics)}
    except Exception as exc:  # noqa: BLE001 - one failing run is recorded, the sweep goes on
        result = {"outcome": "error", "message": f"{type(exc).__name__}: {exc}"}
    row = {"outcome": result["outcome"], **{m: result.get(m) for m in METRICS}, "message": result.get("message") or ""}
    row["wall_s"] = time.perf_counter() - t0
    return row
