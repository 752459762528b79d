"""Planar frames: ``R(θ)`` rotates a vector of a frame at yaw ``θ`` (rad, about z, counter-
clockwise seen from above) to the world: ``v_world = R(θ) v_frame``."""

from __future__ import annotations

import numpy as np


def rotations(yaws) -> np.ndarray:
    """``R(θ_k)`` stacked, shape ``(K, 2, 2)``."""
    yaws = np.asarray(yaws, dtype=float)
    c, s = np.cos(yaws), np.sin(yaws)
    R = np.empty((yaws.size, 2, 2))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1] = c, -s, s, c
    return R


#: ``dR(θ)/dθ = J R(θ)``: the rotation by +90°
J = np.array([[0.0, -1.0], [1.0, 0.0]])
