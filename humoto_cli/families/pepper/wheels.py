"""Wheel velocities of an omnidirectional base (manual Part III ch.2, (2.1)-(2.3)).

Wheel ``i`` touches the ground at ``d_i`` (base frame, m), rolls along the direction
``n_i = (sin θ_i, -cos θ_i)`` (``θ_i`` the yaw of its axle frame, rad) and has radius ``r_i``
(m).  The velocity of its contact point under the planar base motion ``(v, ω)`` (``v`` in
the base frame) is ``v + ω ẑ × d_i``; its rolling component divided by the radius is the
wheel speed (rad/s)::

    w_i = n_iᵀ (v + ω ẑ × d_i) / r_i = (1/r_i) [n_iᵀ, -n_iᵀ (d_i × ẑ)] (v_x, v_y, ω)

so ``w = T (R(yaw)ᵀ v_world, ω)`` with one row of ``T`` per wheel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Wheel:
    position: tuple[float, float]  # contact point d_i, base frame (m)
    yaw: float  # θ_i (rad)
    radius: float  # r_i (m)


def wheel_matrix(wheels: list[Wheel]) -> np.ndarray:
    """``T`` (one row per wheel): wheel speeds (rad/s) from ``(v_x, v_y, ω)`` in the base frame."""
    rows = []
    for w in wheels:
        n = np.array([np.sin(w.yaw), -np.cos(w.yaw)])
        d = np.asarray(w.position, dtype=float)
        d_cross_z = np.array([d[1], -d[0]])  # d × ẑ (planar part)
        rows.append(np.concatenate([n, [-n @ d_cross_z]]) / w.radius)
    return np.array(rows)


def wheel_speeds(T: np.ndarray, yaw: float, velocity_world: np.ndarray, omega: float) -> np.ndarray:
    """Wheel speeds (rad/s) of the base at ``yaw`` moving at ``velocity_world`` (m/s) and
    turning at ``omega`` (rad/s)."""
    c, s = math.cos(yaw), math.sin(yaw)
    vx, vy = float(velocity_world[0]), float(velocity_world[1])
    return T @ np.array([c * vx + s * vy, c * vy - s * vx, omega])  # (R(yaw)ᵀ v, ω)


def saturated(speeds: np.ndarray, limit: float) -> np.ndarray:
    """Which wheels exceed ``limit`` (rad/s) in magnitude."""
    return np.abs(speeds) > limit
