"""A motion as a sequence of segments (the original's deque of ``MotionParameters``), and the
references it gives a preview horizon.

A segment lasts ``duration`` s and commands either a base ``velocity`` [vx, vy] in the robot
frame (m/s) or a base ``position`` [x, y] in the world (m), and an ``angular_velocity`` ω
(rad/s) of the heading.  After the last segment the robot is idle (zero velocity and ω,
holding the position it is commanded to be at).

References over a horizon of ``N`` intervals of ``T`` s starting at ``t`` with the yaw ``θ_0``
(interval ``k`` takes the segment active at its start ``t + kT``):

* heading ``θ_{k+1} = θ_k + ω_k T`` (the original's preview horizon), with ``ω_k`` the mean
  commanded angular velocity of the interval (the original takes the segment's at the
  interval's start; the two differ only on an interval that a segment boundary cuts);
* velocity ``R(θ_{k+1}) v_k`` (world; zero in a position segment);
* position: a position segment's target; in a velocity segment the *commanded path*, the
  integral of the commanded velocity along the commanded heading from the start (an arc per
  segment, in closed form), so that position mode (the original's ``Hierarchy01``) follows the
  same motion as velocity mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...mpc.frames import J, rotations


@dataclass(frozen=True)
class Segment:
    duration: float  # s
    velocity: np.ndarray | None = None  # (2,) robot frame, m/s
    position: np.ndarray | None = None  # (2,) world, m
    angular_velocity: float = 0.0  # rad/s


def arc(yaw: float, omega: float, velocity: np.ndarray, tau):
    """``∫_0^τ R(θ + ω s) v ds``: the displacement at constant robot-frame velocity ``v``
    while the heading turns at ``ω``.  With ``dR(φ)/dφ = J R(φ)``, ``J = [[0, -1], [1, 0]]``:
    ``(J⁻¹/ω) (R(θ + ωτ) - R(θ)) v`` (``τ R(θ) v`` for ``ω = 0``).  ``τ`` a number (the
    result is ``(2,)``) or an array of them (``(K, 2)``)."""
    taus = np.atleast_1d(np.asarray(tau, dtype=float))
    R0 = rotations([yaw])[0]
    if np.all(np.abs(omega * taus) < 1e-12):
        out = taus[:, None] * (R0 @ velocity)
    else:
        R1 = rotations(yaw + omega * taus)
        out = ((R1 - R0) @ velocity) @ (-J).T / omega
    return out if np.ndim(tau) else out[0]


class MotionPlan:
    """Segments from ``t = 0``, a start position and yaw (world)."""

    def __init__(self, segments: list[Segment], position: np.ndarray, yaw: float) -> None:
        self.segments = list(segments)
        self.starts = np.concatenate([[0.0], np.cumsum([s.duration for s in self.segments])])
        # the commanded path at the start of each segment (and of the idle tail)
        self._path: list[tuple[np.ndarray, float]] = [(np.asarray(position, dtype=float), float(yaw))]
        for s in self.segments:
            p, th = self._path[-1]
            if s.position is not None:
                p = np.asarray(s.position, dtype=float)
            elif s.velocity is not None:
                p = p + arc(th, s.angular_velocity, s.velocity, s.duration)
            self._path.append((p, th + s.angular_velocity * s.duration))

    @property
    def duration(self) -> float:
        return float(self.starts[-1])

    def index(self, t: float) -> int:
        """The segment active at ``t`` (``len(segments)`` = idle after the end)."""
        return int(np.searchsorted(self.starts, t + 1e-9, side="right")) - 1 if t < self.duration - 1e-9 else len(self.segments)

    def at(self, t: float) -> Segment:
        i = self.index(t)
        return self.segments[i] if i < len(self.segments) else Segment(np.inf, np.zeros(2))

    def path(self, t: float) -> np.ndarray:
        """The commanded position at ``t`` (world)."""
        return self.paths(np.array([t]))[0]

    def paths(self, times: np.ndarray) -> np.ndarray:
        """The commanded positions at ``times`` (K,) -> (K, 2)."""
        times = np.asarray(times, dtype=float)
        idx = np.array([self.index(t) for t in times])
        out = np.empty((times.size, 2))
        for i in np.unique(idx):
            sel = idx == i
            p, th = self._path[i]
            s = self.segments[i] if i < len(self.segments) else None
            if s is not None and s.position is not None:
                out[sel] = s.position
            elif s is not None and s.velocity is not None:
                out[sel] = p + arc(th, s.angular_velocity, s.velocity, times[sel] - self.starts[i])
            else:
                out[sel] = p
        return out

    def turned(self, t0: float, t1: float) -> float:
        """``∫ ω dt`` over ``[t0, t1]`` (rad): the commanded change of heading, exact across
        segment boundaries (ω is piece-wise constant, zero after the end)."""
        edges = np.clip(self.starts, t0, t1)
        omegas = np.array([s.angular_velocity for s in self.segments])
        return float(np.diff(edges) @ omegas) if omegas.size else 0.0

    def horizon(self, t: float, yaw: float, N: int, T: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``θ_{k+1}`` (N,), velocity references (N, 2), position references (N, 2) of the
        intervals ``[t + kT, t + (k+1)T]``, and their mean angular velocities ``ω_k`` (N,)."""
        ends = t + T * np.arange(N + 1)
        omegas = np.array([self.turned(a, b) / T for a, b in zip(ends[:-1], ends[1:])])
        thetas = yaw + np.cumsum(omegas * T)
        R = rotations(thetas)
        segs = [self.at(a) for a in ends[:-1]]
        vel = np.array([R[k] @ (s.velocity if s.velocity is not None and s.position is None else np.zeros(2))
                        for k, s in enumerate(segs)])
        return thetas, vel, self.paths(ends[1:]), omegas
