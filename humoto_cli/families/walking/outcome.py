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
    return _outside(float(point[0]), float(point[1]), _rectangle(support))


def margin(point, support) -> float:
    """The signed distance (m) of ``point`` to the boundary of the support rectangle: positive
    inside, minus :func:`outside` outside."""
    return _margin(float(point[0]), float(point[1]), _rectangle(support))


def _rectangle(support) -> tuple[float, ...]:
    """The support's numbers as floats: its position, ``cos``, ``sin`` of its yaw, the lower
    and upper CoP bounds (in its frame)."""
    c, s = _cos_sin(support.yaw)
    (px, py), (lx, ly), (ux, uy) = support.position.tolist(), support.lower.tolist(), support.upper.tolist()
    return px, py, c, s, lx, ly, ux, uy


def _outside(x: float, y: float, rect: tuple[float, ...]) -> float:
    """:func:`outside` of the point ``(x, y)`` and a support's :func:`_rectangle`: with
    ``q = R(yaw)ᵀ (point - position)`` the point in the support's frame, the length of what
    ``q`` exceeds the bounds by."""
    px, py, c, s, lx, ly, ux, uy = rect
    dx, dy = x - px, y - py
    qx, qy = c * dx + s * dy, c * dy - s * dx
    dx = max(lx - qx, qx - ux, 0.0)
    dy = max(ly - qy, qy - uy, 0.0)
    return math.sqrt(dx * dx + dy * dy)


def _margin(x: float, y: float, rect: tuple[float, ...]) -> float:
    """:func:`margin` of the point ``(x, y)`` and a support's :func:`_rectangle`."""
    px, py, c, s, lx, ly, ux, uy = rect
    dx, dy = x - px, y - py
    qx, qy = c * dx + s * dy, c * dy - s * dx
    inside = min(qx - lx, qy - ly, ux - qx, uy - qy)
    return inside if inside >= 0 else -_outside(x, y, rect)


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

    def _capture_point(self, c: list[float], h: float) -> tuple[float, float]:
        """``ξ = [x, y] + [ẋ, ẏ] / ω`` of the CoM state ``c`` (floats) at the height ``h``."""
        x, vx, _, y, vy, _ = c
        if h != self._height:
            self._height, self._omega = h, omega(h, self.gravity)
        return x + vx / self._omega, y + vy / self._omega

    def check(self, r: StepRecord) -> tuple[str, str] | None:
        return self._check(r, r.state.cstate.tolist(), _rectangle(r.support), None)

    def _check(self, r: StepRecord, c: list[float], rect: tuple, xi: float | None) -> tuple[str, str] | None:
        """:meth:`check` on the record's CoM state ``c`` and support ``rect`` (floats, of
        :func:`_rectangle`), with the capture point's distance outside the support if known."""
        if not all(map(math.isfinite, c)):
            return "diverged", "the CoM state is not finite"
        d = _outside(c[0], c[3], rect)
        if d > self.divergence_distance:
            return "diverged", f"the CoM is {d:.3g} m from the support (divergence_distance {self.divergence_distance:g} m)"
        if d > self.fall_distance:
            return "fell", f"the CoM is {d:.3g} m from the support (fall_distance {self.fall_distance:g} m)"
        if xi is None:
            xi = _outside(*self._capture_point(c, r.state.com_height), rect)
        if xi <= self.reach:
            self.since = None
            return None
        self.since = r.t if self.since is None else self.since
        if r.t - self.since > self.fall_time - 1e-9:
            return "fell", (f"the capture point has been beyond the reachable region (reach {self.reach:g} m) since "
                            f"t = {self.since:g} s, longer than fall_time {self.fall_time:g} s")
        return None

    def measures(self, r: StepRecord) -> dict:
        c, rect = r.state.cstate.tolist(), _rectangle(r.support)
        return self._measures(r, c, rect, _outside(*self._capture_point(c, r.state.com_height), rect))

    def _measures(self, r: StepRecord, c: list[float], rect: tuple, xi: float) -> dict:
        tracking = None
        references = r.references
        if references is not None:
            v = references["walk_velocity"]
            tracking = (c[1] - v.item(0), c[4] - v.item(1))
        cop = r.cop
        return {"cop_margin": _margin(cop.item(0), cop.item(1), rect), "capture_point_error": xi, "tracking_error": tracking}

    def assess(self, r: StepRecord) -> tuple[tuple[str, str] | None, dict]:
        """``(check(r), measures(r))``, the state, the support and the capture point read once."""
        c, rect = r.state.cstate.tolist(), _rectangle(r.support)
        xi = _outside(*self._capture_point(c, r.state.com_height), rect)
        return self._check(r, c, rect, xi), self._measures(r, c, rect, xi)


def criteria(scenario) -> WalkingCriteria:
    return WalkingCriteria(scenario)
