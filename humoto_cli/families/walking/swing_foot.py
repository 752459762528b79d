"""Swing foot trajectory (manual Part II 2.7), per axis, time in seconds.

A cubic ``y(t) = a t³ + b t² + c t + d`` (2.50) from the current position and velocity
(2.52: ``d = y_i``, ``c = ẏ_i``) to a target reached with zero velocity at ``t_f`` (2.53).
Solving (2.58) for ``a, b``::

    a = ẏ_i / t_f² - 2 (y_f - y_i) / t_f³        b = 3 (y_f - y_i) / t_f² - 2 ẏ_i / t_f

so the acceleration now is ``2b = 6 (y_f - y_i) / t_f² - 4 ẏ_i / t_f`` (2.59) and the jerk
``6a = -12 (y_f - y_i) / t_f³ + 6 ẏ_i / t_f²`` (2.61).  Manual typos: (2.51) writes the third
derivative as ``ÿ``; (2.61) writes ``6 ẏ_i / t_f`` in its constant part (``6 / t_f²``, as in
(2.62), is what the derivation gives); (2.53) writes ``t`` for ``t_f``.

x and y target the landing position (2.55); z targets the step height until half of the
single support and the ground after (2.54).  The trajectory is replanned at every control
step from the current state (receding horizon), so a moving landing target is followed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Cubic:
    """Coefficients per axis (arrays), time from the current instant."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray

    @classmethod
    def to_rest(cls, y_i, v_i, y_f, t_f) -> Cubic:
        y_i, v_i, y_f = (np.asarray(v, dtype=float) for v in (y_i, v_i, y_f))
        t_f = np.asarray(t_f, dtype=float)
        delta = y_f - y_i
        return cls(v_i / t_f**2 - 2 * delta / t_f**3, 3 * delta / t_f**2 - 2 * v_i / t_f, v_i, y_i)

    def position(self, t):
        return ((self.a * t + self.b) * t + self.c) * t + self.d

    def velocity(self, t):
        return (3 * self.a * t + 2 * self.b) * t + self.c

    def acceleration(self, t):
        return 6 * self.a * t + 2 * self.b

    @property
    def jerk(self) -> np.ndarray:
        return 6 * self.a


class SwingState:
    """The swing foot now: ``position``, ``velocity`` ([x, y, z] world, m and m/s), the desired
    ``acceleration`` now (2b, 2.59-2.60) and the initial ``jerk`` of x, y (2.61-2.62; z is not
    penalised: 0), the rows of one read-only (4, 3) array made in one allocation, each row
    given when read (a step makes one; most are never read but by the log)."""

    __slots__ = ("rows",)

    def __init__(self, rows: np.ndarray) -> None:
        rows.setflags(write=False)
        self.rows = rows

    position, velocity, acceleration, jerk = (property(lambda self, k=k: self.rows[k]) for k in range(4))

    def __repr__(self) -> str:
        return (f"SwingState(position={self.position!r}, velocity={self.velocity!r}, "
                f"acceleration={self.acceleration!r}, jerk={self.jerk!r})")


def swing_step(position, velocity, landing_xy: np.ndarray, elapsed: float, ss_duration: float, step_height: float,
               ground: float, dt: float) -> tuple[SwingState, list[float], list[float]]:
    """The swing state now (with the desired acceleration and jerk of the plan) and the
    position and velocity ``dt`` later (lists [x, y, z]) from the ``position`` and
    ``velocity`` now ([x, y, z], floats) towards ``landing_xy`` (an array [x, y]).  A step
    across the apex switches the z target at half of the single support, as (2.54)
    prescribes.

    The cubic (x, y to ``landing_xy`` in the remaining time; z to ``ground + step_height`` at
    half of the single support, to ``ground`` after it) is evaluated axis by axis on Python
    floats, by the operations of :class:`Cubic` (:func:`_to_rest_at`): three-element arrays
    cost more in calls than in arithmetic."""
    remaining = ss_duration - elapsed
    half = ss_duration / 2
    ground = float(ground)
    if elapsed < half:
        t_z, z_f = half - elapsed, ground + step_height
    else:
        t_z, z_f = remaining, ground
    (x, y, z), (vx, vy, vz) = position, velocity
    fx, fy = landing_xy.tolist()
    dt = min(dt, remaining)
    ax, bx, px, wx = _to_rest_at(x, vx, fx, remaining, dt)
    ay, by, py, wy = _to_rest_at(y, vy, fy, remaining, dt)
    az, bz, pz, wz = _to_rest_at(z, vz, z_f, t_z, dt)
    rows = [x, y, z, vx, vy, vz, 2 * bx, 2 * by, 2 * bz, 6 * ax, 6 * ay, 0.0]
    now = SwingState(np.array(rows, dtype=float).reshape(4, 3))  # (floats: no dtype to discover)
    to_apex = half - elapsed
    if 0 < to_apex < dt:
        descent = Cubic.to_rest(ground + step_height, 0.0, ground, remaining - to_apex)
        pz, wz = float(descent.position(dt - to_apex)), float(descent.velocity(dt - to_apex))
    return now, [px, py, pz], [wx, wy, wz]


def _to_rest_at(y_i: float, v_i: float, y_f: float, t_f: float, dt: float) -> tuple[float, float, float, float]:
    """One axis of :meth:`Cubic.to_rest` (``a``, ``b``) and its position and velocity at ``dt``."""
    t2 = t_f * t_f
    delta = y_f - y_i
    a = v_i / t2 - 2 * delta / (t2 * t_f)
    b = 3 * delta / t2 - 2 * v_i / t_f
    return a, b, ((a * dt + b) * dt + v_i) * dt + y_i, (3 * a * dt + 2 * b) * dt + v_i
