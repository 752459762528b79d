"""How a run ends, watched while it runs: the loop feeds every record to a :class:`Monitor`,
which asks the family's criteria (:meth:`~humoto_cli.families.base.Family.criteria`, each
family's ``outcome`` module) whether the robot fell or diverged, and keeps the run's metrics.

Outcomes (:data:`OUTCOMES`):

* ``completed``: the plan or the scenario's duration was reached;
* ``fell``: the family's fall criterion held (walking: the capture point beyond the region
  it can still step to for longer than ``outcome.fall_time``, or the CoM farther than
  ``outcome.fall_distance`` from the support; Pepper: the CoP out of the base square by more
  than ``outcome.cop_tolerance``);
* ``diverged``: a non-finite state or task, or the CoM (Pepper: the body) farther than
  ``outcome.divergence_distance`` from the support;
* ``infeasible``: a hard level could not be met (method ``qp``);
* ``solver_failed``: the solver stopped without a solution (iterations, time limit, failure).

Metrics (SI), over the records of the run up to its end:

* ``max_cop_margin``: the smallest signed distance of the CoP to its support boundary (m;
  positive inside, negative outside): the worst margin of the run;
* ``max_capture_point_error``: the largest distance of the capture point outside the support (m);
* ``tracking_rms``: the RMS of the velocity tracking error over the control steps (m/s);
* ``steps``: control steps; ``step_median_s``: the median wall time of one (s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..families.base import Record, Scenario

OUTCOMES = ("completed", "fell", "diverged", "infeasible", "solver_failed")


@dataclass(frozen=True)
class Event:
    """The run failed at a record: ``outcome`` (``fell`` or ``diverged``) and why."""

    outcome: str
    message: str


class Monitor:
    """Fed every record (and the state after the last step); tells when the run failed."""

    def __init__(self, scenario: Scenario) -> None:
        self.criteria = scenario.family.criteria(scenario)
        #: ``(check(record), measures(record))`` in one call, when the criteria offer it
        self.assess = getattr(self.criteria, "assess", None)
        self.cop_margin: float | None = None
        self.capture_point_error: float | None = None
        self.tracking = [0.0, 0]  # sum of squared errors, count

    def step(self, record: Record) -> Event | None:
        """The failure at ``record`` if any; the record's measures (those the family has:
        ``cop_margin``, ``capture_point_error``, ``tracking_error``) go into the metrics."""
        if self.assess is not None:
            event, m = self.assess(record)
        else:
            event, m = self.criteria.check(record), self.criteria.measures(record)
        margin, error, tracking = m.get("cop_margin"), m.get("capture_point_error"), m.get("tracking_error")
        if _finite(margin):
            self.cop_margin = margin if self.cop_margin is None else min(margin, self.cop_margin)
        if _finite(error):
            self.capture_point_error = max(error, self.capture_point_error or 0.0)
        if _finite(tracking):
            self.tracking[0] += float(sum([e * e for e in tracking]))
            self.tracking[1] += 1
        return None if event is None else Event(*event)

    def metrics(self) -> dict[str, float | None]:
        """The metrics of the records so far; ``None`` for what the family does not measure."""
        total, n = self.tracking
        return {"max_cop_margin": self.cop_margin, "max_capture_point_error": self.capture_point_error,
                "tracking_rms": math.sqrt(total / n) if n else None}


def _finite(value) -> bool:
    """Whether a measure (a float, a tuple of floats or an array) is given and finite."""
    if isinstance(value, float):  # (first: the common case, numpy's floats included)
        return math.isfinite(value)
    if value is None:
        return False
    if isinstance(value, tuple):
        return all(map(math.isfinite, value))
    return bool(np.isfinite(value).all())
