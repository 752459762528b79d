"""When a linear run failed (:mod:`humoto_cli.sim.monitor`): a linear system has no support
to fall from, so only ``diverged`` — a state that is not finite — ends a run early; it has
none of the walking metrics (CoP, capture point, velocity tracking)."""

from __future__ import annotations

import numpy as np

from .model import LinearRecord


class LinearCriteria:
    def check(self, r: LinearRecord) -> tuple[str, str] | None:
        return None if np.all(np.isfinite(r.x)) else ("diverged", "the state is not finite")

    def measures(self, r: LinearRecord) -> dict:
        return {}


def criteria(scenario) -> LinearCriteria:
    return LinearCriteria()
