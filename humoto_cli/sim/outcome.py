"""One run reduced to its outcome and metrics: what a study (``hmt sweep``) keeps of a run.

The outcomes, their criteria and the metrics: :mod:`.monitor`.
"""

from __future__ import annotations

from pathlib import Path

from ..families import load_scenario
from ..families.base import Scenario
from ..paths import resolve_spec
from .run import simulate

#: the keys of :func:`run_outcome`'s dict, in order
KEYS = ("outcome", "outcome_t", "outcome_step", "max_cop_margin", "max_capture_point_error", "tracking_rms", "steps",
        "step_median_s", "message")


def flat(summary: dict) -> dict:
    """The outcome of a run's summary (``hmt simulate --json``) as :func:`run_outcome` gives it."""
    return {key: summary["metrics"][key] if key in summary["metrics"] else summary[key] for key in KEYS}


def run_outcome(scenario_source: str | Path | Scenario, overrides: list[str] | None = None) -> dict:
    """Run a scenario without a log and return its outcome as one flat dict::

        {"outcome": str,                  # completed | fell | diverged | infeasible | solver_failed
         "outcome_t": float | None,       # when it happened (s); completed: the end of the run
         "outcome_step": int | None,      # at which control step
         "max_cop_margin": float | None,  # the smallest signed CoP distance to its support boundary (m)
         "max_capture_point_error": float,  # the largest capture point distance outside the support (m)
         "tracking_rms": float | None,    # RMS velocity tracking error (m/s)
         "steps": int,                    # control steps run
         "step_median_s": float,          # median wall time of a step (s)
         "message": str}                  # why it failed ("" when completed)

    the same values as ``hmt simulate SOURCE --set OVERRIDE ... --json`` (its ``outcome``,
    ``outcome_t``, ``outcome_step``, ``metrics`` and ``message``; ``step_median_s`` is a wall
    time).  ``scenario_source``: a scenario file, a shipped name (``wpg04/push_recovery``) or
    an already compiled :class:`~humoto_cli.families.base.Scenario` (a worker reuses its
    compiled controllers; ``overrides`` must then be empty).  Raises
    :class:`~humoto_cli.errors.SpecError` for invalid input."""
    if isinstance(scenario_source, Scenario):
        if overrides:
            raise ValueError("overrides apply when a scenario is loaded: pass its source, not the compiled scenario")
        scenario = scenario_source
    else:
        path = resolve_spec(str(scenario_source)) or Path(scenario_source)
        scenario = load_scenario(path, list(overrides or []))
    return flat(simulate(scenario).summary(scenario.name))
