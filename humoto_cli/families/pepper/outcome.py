"""When a Pepper run failed, and its measures (:mod:`humoto_cli.sim.monitor`), world axes, SI.

The support is the base square: the CoP offset from the base CoM ``p - c_s`` within
``±h`` on both world axes, ``h = support_radius / √2`` (the controller's ``cop_support``).

* ``diverged``: the state is not finite, or the body CoM is farther than
  ``outcome.divergence_distance`` (0.5 m) from the base CoM;
* ``fell``: the CoP is out of the base square by more than ``outcome.cop_tolerance`` (0.01 m).

Measures: the CoP margin ``h - max |p - c_s|`` (m, positive inside); the capture point of
the body ``c_d + ċ_d / ω_d`` (``ω_d = sqrt(g / z_d)``) out of the base square
(``max(0, max |ξ - c_s| - h)``, m); the base velocity minus the reference of the first
interval (m/s).
"""

from __future__ import annotations

import math

import numpy as np

from .model import PepperRecord


class PepperCriteria:
    """The checks of every record, on the few numbers they need (Python floats: a record's
    check is a handful of arithmetic operations)."""

    def __init__(self, scenario) -> None:
        o, cfg = scenario.spec.outcome, scenario.config
        self.tolerance, self.divergence_distance = o.cop_tolerance, o.divergence_distance
        self.half_side = cfg.limits.cop_half_side
        self.omega_body = float(np.sqrt(cfg.model.gravity / cfg.model.body_height))

    def check(self, r: PepperRecord) -> tuple[str, str] | None:
        return self._check(r.state.base.tolist(), r.state.body.tolist(), self._margin(r))

    def _check(self, base: list, body: list, margin: float) -> tuple[str, str] | None:
        """The failure of the state ``base, body`` (``(2, 3)`` lists) with CoP ``margin``, if any."""
        if not all(map(math.isfinite, (*base[0], *base[1], *body[0], *body[1]))):
            return "diverged", "the state is not finite"
        d = math.hypot(body[0][0] - base[0][0], body[1][0] - base[1][0])
        if d > self.divergence_distance:
            return "diverged", f"the body is {d:.3g} m from the base (divergence_distance {self.divergence_distance:g} m)"
        out = -margin
        if out > self.tolerance:
            return "fell", f"the CoP is {out:.3g} m out of the base square (cop_tolerance {self.tolerance:g} m)"
        return None

    def _margin(self, r: PepperRecord, base: list | None = None) -> float:
        (bx, _, _), (by, _, _) = r.state.base.tolist() if base is None else base
        px, py = r.cop.tolist()
        return self.half_side - _max_abs(px - bx, py - by)

    def measures(self, r: PepperRecord) -> dict:
        return self._measures(r, r.state.base.tolist(), r.state.body.tolist(), self._margin(r))

    def _measures(self, r: PepperRecord, base: list, body: list, margin: float) -> dict:
        (bx, bvx, _), (by, bvy, _) = base
        (dx, dvx, _), (dy, dvy, _) = body
        w = self.omega_body
        xi_x, xi_y = dx + dvx / w, dy + dvy / w  # the capture point of the body
        tracking = None
        if r.horizon is not None:
            vx, vy = r.horizon.velocity_ref[0].tolist()
            tracking = (bvx - vx, bvy - vy)
        return {"cop_margin": margin, "capture_point_error": max(0.0, _max_abs(xi_x - bx, xi_y - by) - self.half_side),
                "tracking_error": tracking}

    def assess(self, r: PepperRecord) -> tuple[tuple[str, str] | None, dict]:
        """``(check(r), measures(r))``, the state read and the CoP margin found once."""
        base, body = r.state.base.tolist(), r.state.body.tolist()
        margin = self._margin(r, base)
        return self._check(base, body, margin), self._measures(r, base, body, margin)


def _max_abs(a: float, b: float) -> float:
    """``max(|a|, |b|)``, NaN when either is (as ``np.max`` of them)."""
    a, b = abs(a), abs(b)
    return a if a >= b or a != a else b


def criteria(scenario) -> PepperCriteria:
    return PepperCriteria(scenario)
