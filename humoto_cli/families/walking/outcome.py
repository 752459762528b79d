"""When a walking run failed, and its measures (:mod:`humoto_cli.sim.monitor`), world frame, SI.

The support region of a record is the rectangle that holds the CoP now: the support's frame
(position, yaw) and the CoP bounds in it (a foot in a single support, the feet's hull in a
double support).  With ``ω = sqrt(g / c^z)`` the capture point is ``ξ = c + ċ / ω``: where
the CoP must go for the CoM to come to rest above it.

* ``diverged``: the CoM state is not finite, or the CoM is farther than
  ``outcome.divergence_distance`` (0.5 m) from the support region;
* ``fell``: the CoM is farther than ``outcome.fall_distance`` (0.25 m) from the support
  region, or the capture point stays farther than ``outcome.reach`` (default the robot's
  ``feet.max_step_length``: where the next step can still put a foot) from the support region
  for ``outcome.fall_time`` or longer (default one step: single + transitional double
  support), counted from the first record it is beyond.

Measures: the CoP's signed distance to the support boundary (positive inside), the capture
point's distance outside the support, and the CoM velocity minus the reference of the
step's first interval (m/s, world).
"""

from __future__ import annotations

import math
from functools import lru_cache


from .model import StepRecord
from .point_mass import omega


def outside(point, support) -> float:
    """The distance (m) of ``point`` (world [x, y]) to the support rectangle, 0 inside."""
    (qx, qy), lo, hi = _local(point, support), support.lower, support.upper
    dx = max(float(lo[0]) - qx, qx - float(hi[0]), 0.0)
    dy = max(float(lo[1]) - qy, qy - float(hi[1]), 0.0)
    return math.sqrt(dx * dx + dy * dy)


def margin(point, support) -> float:
    """The signed distance (m) of ``point`` to the boundary of the support rectangle: positive
    inside, minus :func:`outside` outside."""
    (qx, qy), lo, hi = _local(point, support), support.lower, support.upper
    inside = min(qx - float(lo[0]), qy - float(lo[1]), float(hi[0]) - qx, float(hi[1]) - qy)
    return inside if inside >= 0 else -outside(point, support)


def _local(point, support) -> tuple[float, float]:
    """``R(yaw)ᵀ (point - position)``: the point in the support's frame, on floats."""
    c, s = _cos_sin(support.yaw)
    dx, dy = float(point[0]) - float(support.position[0]), float(point[1]) - float(support.position[1])
    return c * dx + s * dy, c * dy - s * dx


@lru_cache(maxsize=256)
def _cos_sin(yaw: float) -> tuple[float, float]:
    """``cos``, ``sin`` of a support's yaw (a walk has few)."""
    return math.cos(yaw), math.sin(yaw)


class WalkingCriteria:
    def __init__(self, scenario) -> None:
        o, cfg = scenario.spec.outcome, scenario.config
        self.fall_distance, self.divergence_distance = o.fall_distance, o.divergence_distance
        self.reach = scenario.robot.feet.max_step_length if o.reach is None else o.reach
        self.fall_time = (cfg.timing.ss_ms + cfg.timing.tds_ms) / 1000 if o.fall_time is None else o.fall_time
        self.gravity = cfg.gravity
        self.since: float | None = None  # when the capture point left the reachable region
        self._height, self._omega = None, None  # ω of the last CoM height seen

    def _capture_point(self, r: StepRecord) -> tuple[float, float]:
        x, vx, _, y, vy, _ = r.state.cstate.tolist()
        h = r.state.com_height
        if h != self._height:
            self._height, self._omega = h, omega(h, self.gravity)
        return x + vx / self._omega, y + vy / self._omega  # [x, y] + [ẋ, ẏ] / ω

    def check(self, r: StepRecord) -> tuple[str, str] | None:
        return self._check(r, None)

    def _check(self, r: StepRecord, xi: float | None) -> tuple[str, str] | None:
        """:meth:`check`, with the capture point's distance outside the support if known."""
        c = r.state.cstate.tolist()
        if not all(map(math.isfinite, c)):
            return "diverged", "the CoM state is not finite"
        d = outside((c[0], c[3]), r.support)
        if d > self.divergence_distance:
            return "diverged", f"the CoM is {d:.3g} m from the support (divergence_distance {self.divergence_distance:g} m)"
        if d > self.fall_distance:
            return "fell", f"the CoM is {d:.3g} m from the support (fall_distance {self.fall_distance:g} m)"
        if xi is None:
            xi = outside(self._capture_point(r), r.support)
        if xi <= self.reach:
            self.since = None
            return None
        self.since = r.t if self.since is None else self.since
        if r.t - self.since > self.fall_time - 1e-9:
            return "fell", (f"the capture point has been beyond the reachable region (reach {self.reach:g} m) since "
                            f"t = {self.since:g} s, longer than fall_time {self.fall_time:g} s")
        return None

    def measures(self, r: StepRecord) -> dict:
        return self._measures(r, outside(self._capture_point(r), r.support))

    def _measures(self, r: StepRecord, xi: float) -> dict:
        tracking = None
        if r.program_step is not None:
            c, v = r.state.cstate, r.program_step.references["walk_velocity"]
            tracking = (float(c[1]) - float(v[0]), float(c[4]) - float(v[1]))
        return {"cop_margin": margin(r.cop, r.support), "capture_point_error": xi, "tracking_error": tracking}

    def assess(self, r: StepRecord) -> tuple[tuple[str, str] | None, dict]:
        """``(check(r), measures(r))``, the capture point found once."""
        xi = outside(self._capture_point(r), r.support)
        return self._check(r, xi), self._measures(r, xi)


def criteria(scenario) -> WalkingCriteria:
    return WalkingCriteria(scenario)
