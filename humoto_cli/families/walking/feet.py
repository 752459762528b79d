"""Foot geometry of a biped (Humoto's ``RobotFootParameters``), lengths in metres.

Frames: a foot frame has its origin at the foot centre, x forward; an *aligned double
support* (ADS: both feet side by side at the default distance) has its frame midway between
the feet.  Bounds are ``(lower, upper)`` pairs of 2-vectors ``[x, y]``:

* CoP in a single support: the foot rectangle ``±(length/2, width/2)``; in an ADS the
  rectangle around both feet ``±(length/2, (width + default distance)/2)``;
* a footstep in the frame of the preceding single support: ``x ∈ ±max_step_length``,
  ``|y| ∈ [min_distance, max_distance]`` on the side of the stepping foot;
* a step between an ADS and a single support is fixed (``x = 0``, ``y = ±default/2``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np


def _frozen(*arrays: np.ndarray):
    for a in arrays:
        a.setflags(write=False)
    return arrays if len(arrays) > 1 else arrays[0]


def rotation(yaw: float) -> np.ndarray:
    """2-D rotation by ``yaw`` (rad): frame -> world."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


Bounds = tuple[np.ndarray, np.ndarray]  # read-only (cached per foot geometry)


@dataclass(frozen=True)
class FootParameters:
    max_step_length: float = 0.2
    min_feet_distance: float = 0.19
    max_feet_distance: float = 0.3
    default_feet_distance: float = 0.19
    foot_length: float = 0.1372
    foot_width: float = 0.058

    def side(self, left: bool) -> float:
        return 1.0 if left else -1.0

    @cache
    def cop_bounds(self, double_support: bool) -> Bounds:
        half_y = (self.foot_width + self.default_feet_distance) / 2 if double_support else self.foot_width / 2
        ub = np.array([self.foot_length / 2, half_y])
        return _frozen(-ub, ub)

    @cache
    def step_bounds(self, left: bool) -> Bounds:
        """Position of the ``left`` (or right) foot in the frame of the preceding support foot."""
        s = self.side(left)
        y = sorted((s * self.min_feet_distance, s * self.max_feet_distance))
        return _frozen(np.array([-self.max_step_length, y[0]]), np.array([self.max_step_length, y[1]]))

    @cache
    def fixed_offset(self, left: bool) -> np.ndarray:
        """The ``left`` foot in its ADS frame, or an ADS seen from the *other* foot."""
        return _frozen(np.array([0.0, self.side(left) * self.default_feet_distance / 2]))

    @cache
    def fixed_bounds(self, left: bool) -> Bounds:
        p = self.fixed_offset(left)
        return p, p

    def foot_from_ads(self, left: bool, yaw: float, ads_position: np.ndarray) -> np.ndarray:
        return ads_position + rotation(yaw) @ self.fixed_offset(left)
