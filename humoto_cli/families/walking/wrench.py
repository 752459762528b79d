"""External wrenches on a walking robot (manual Part II 3.4-3.6): moving a wrench to the CoM,
the wrench of a carried object, a partner's force, and their prediction over a horizon.

A wrench is ``h = (f, n)`` (6,): force (N) and moment (N·m) in world axes; "at the CoM"
means ``n`` is the moment about the CoM.  The wrench *on the robot*.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .point_mass import G


def skew(t: np.ndarray) -> np.ndarray:
    """``[t]×``: ``[t]× v = t × v``."""
    x, y, z = np.asarray(t, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def to_com(h: np.ndarray, R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """A wrench measured in a frame with rotation ``R`` (3x3, frame to world axes) at ``t``
    (its origin relative to the CoM, world axes), moved to the CoM (3.42)-(3.43):
    ``H = [[R, 0], [[t]× R, R]]``, i.e. ``f' = R f``, ``n' = t × (R f) + R n``."""
    H = np.block([[R, np.zeros((3, 3))], [skew(t) @ R, R]])
    return H @ np.asarray(h, dtype=float)


def object_wrench(mass: float, offset: np.ndarray, g: float = G) -> np.ndarray:
    """The weight of an object of ``mass`` (kg) held with its CoM at ``offset`` from the
    robot's CoM (m, world axes): ``f = (0, 0, -m g)``, ``n = offset × f`` (3.44, with the
    sign of the wrench on the robot)."""
    f = np.array([0.0, 0.0, -mass * g])
    return np.concatenate([f, np.cross(np.asarray(offset, dtype=float), f)])


def yaw_rotation(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class ForceSegment:
    """From ``at`` (s) on: ``value + rate (t - at)`` (force N, moment N·m, in the sensor frame)."""

    at: float
    value: np.ndarray  # (6,) force then moment
    rate: np.ndarray  # (6,) per second


@dataclass(frozen=True)
class Environment:
    """What acts on the robot besides its feet: a carried object (rigidly held at a constant
    offset from the CoM), a partner's wrench profile measured in a sensor frame, and a partner
    that resists the robot's velocity (``-damping ċ``, N·s/m)."""

    object_mass: float = 0.0
    object_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    profile: tuple[ForceSegment, ...] = ()
    sensor_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    sensor_position: np.ndarray = field(default_factory=lambda: np.zeros(3))  # relative to the CoM
    damping: float = 0.0
    gravity: float = G

    def object(self) -> np.ndarray:
        """The carried object's wrench on the robot (:func:`object_wrench`), made once (read-only)."""
        made = self.__dict__.get("_object")
        if made is None:
            made = object_wrench(self.object_mass, self.object_offset, self.gravity)
            made.setflags(write=False)
            self.__dict__["_object"] = made  # (a frozen dataclass: its fields are not this cache)
        return made

    def partner(self, t: float, com_velocity: np.ndarray) -> np.ndarray:
        """The partner's wrench at ``t`` moved to the CoM, plus the damping force."""
        h = np.zeros(6)
        active = [s for s in self.profile if s.at <= t + 1e-12]
        if active:
            s = active[-1]
            h = to_com(s.value + s.rate * (t - s.at), self.sensor_rotation, self.sensor_position)
        h[:2] -= self.damping * np.asarray(com_velocity, dtype=float)
        return h


def predict(h0: np.ndarray, slope: np.ndarray | None, times: np.ndarray) -> np.ndarray:
    """The wrench at ``times`` (s after now, (N,)): constant ``h_k = h_0`` (3.40), or linear
    ``h_k = h_0 + slope t_k`` (3.41) given ``slope`` (per second)."""
    h = np.tile(np.asarray(h0, dtype=float), (len(times), 1))
    if slope is not None:
        h += np.outer(times, slope)
    return h
