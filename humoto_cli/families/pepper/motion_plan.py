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

A run's horizons depend only on the time and on the heading each step starts from, which the
model advances by the commanded turns: :class:`Horizons` makes them before the run, all at
once (arrays over steps and intervals), and a control step picks its row.
"""

from __future__ import annotations

from bisect import bisect_right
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
    """Segments from ``t = 0``, a start position and yaw (world).

    What a horizon needs of the segments is tabulated here once (start times, angular
    velocities, commanded robot-frame velocities, the commanded path at each segment's start):
    a control step's :meth:`horizon` is a few array operations over its ``N`` intervals."""

    def __init__(self, segments: list[Segment], position: np.ndarray, yaw: float) -> None:
        self.segments = list(segments)
        self.starts = np.concatenate([[0.0], np.cumsum([s.duration for s in self.segments])])
        self.starts.setflags(write=False)
        self._starts = self.starts.tolist()
        self._duration = float(self.starts[-1])
        self._omegas = np.array([s.angular_velocity for s in self.segments], dtype=float)
        # the segments' ω and commanded robot-frame velocities (x + iy), and the idle tail's
        # (zero) as entry len(segments)
        self._omega_of = np.append(self._omegas, 0.0)
        self._omega_list = self._omega_of.tolist()
        self._velocity_c = np.array([complex(*s.velocity) if s.velocity is not None and s.position is None else 0j
                                     for s in self.segments] + [0j])
        self._idle = Segment(np.inf, np.zeros(2))
        # the commanded path at the start of each segment (and of the idle tail)
        self._path: list[tuple[np.ndarray, float]] = [(np.asarray(position, dtype=float), float(yaw))]
        for s in self.segments:
            p, th = self._path[-1]
            if s.position is not None:
                p = np.asarray(s.position, dtype=float)
            elif s.velocity is not None:
                p = p + arc(th, s.angular_velocity, s.velocity, s.duration)
            self._path.append((p, th + s.angular_velocity * s.duration))
        # per segment, how its commanded path goes on (:meth:`_segment_paths`), as complex
        # numbers x + iy: p + (e^{i(θ + ωτ)} - e^{iθ}) v / (iω), or p + τ e^{iθ} v where ω τ = 0
        self._arcs: list[tuple | None] = []
        for i, (p, th) in enumerate(self._path):
            s = self.segments[i] if i < len(self.segments) else None
            if s is not None and s.position is None and s.velocity is not None:
                omega, v = float(s.angular_velocity), complex(*s.velocity)
                e0 = complex(np.exp(1j * th))
                self._arcs.append((th, omega, e0, e0 * v, v / (1j * omega) if omega else 0j))
            else:
                self._arcs.append(None)
        # where the path starts in each segment (a position segment: its target, held)
        self._held = [complex(*p) for p, _ in self._path]
        for i, s in enumerate(self.segments):
            if s.position is not None:
                self._held[i] = complex(*s.position)
        self._offsets: dict[tuple[int, float], np.ndarray] = {}

    @property
    def duration(self) -> float:
        return self._duration

    def index(self, t: float) -> int:
        """The segment active at ``t`` (``len(segments)`` = idle after the end)."""
        return bisect_right(self._starts, t + 1e-9) - 1 if t < self._duration - 1e-9 else len(self.segments)

    def _indices(self, times: np.ndarray) -> np.ndarray:
        """:meth:`index` of every entry of ``times``."""
        idx = np.searchsorted(self.starts, times + 1e-9, side="right") - 1
        idx[times >= self._duration - 1e-9] = len(self.segments)
        return idx

    def at(self, t: float) -> Segment:
        i = self.index(t)
        return self.segments[i] if i < len(self.segments) else self._idle

    def path(self, t: float) -> np.ndarray:
        """The commanded position at ``t`` (world)."""
        return self.paths(np.array([t]))[0]

    def paths(self, times: np.ndarray) -> np.ndarray:
        """The commanded positions at ``times`` (K,) -> (K, 2)."""
        times = np.asarray(times, dtype=float).ravel()
        return self._paths(times).view(float).reshape(-1, 2)

    def _paths(self, times: np.ndarray) -> np.ndarray:
        """The commanded positions at ``times`` (K,) as complex numbers ``x + iy``: a position
        segment's target, the arc of a velocity segment from its start, else the path where
        the segment starts."""
        idx = self._indices(times)
        lo, hi = int(idx.min()), int(idx.max())
        if lo == hi:
            return self._segment_paths(lo, times)
        out = np.empty(times.size, dtype=complex)
        for i in range(lo, hi + 1):
            sel = idx == i
            if sel.any():
                out[sel] = self._segment_paths(i, times[sel])
        return out

    def _segment_paths(self, i: int, times: np.ndarray) -> np.ndarray:
        """:meth:`_paths` at ``times`` in segment ``i``.  Where ``|ω τ| < 1e-12`` (the first
        instants of a turning segment) the arc is the straight line, as in :func:`arc`."""
        a = self._arcs[i]
        if a is None:
            return np.full(times.size, self._held[i])
        th, omega, e0, e0v, k = a
        taus = times - self.starts[i]
        if omega == 0.0:
            return self._held[i] + taus * e0v
        z = self._held[i] + (np.exp(1j * (th + omega * taus)) - e0) * k
        small = np.abs(omega * taus) < 1e-12
        if small.any():
            z[small] = self._held[i] + taus[small] * e0v
        return z

    def turned(self, t0: float, t1: float) -> float:
        """``∫ ω dt`` over ``[t0, t1]`` (rad): the commanded change of heading, exact across
        segment boundaries (ω is piece-wise constant, zero after the end)."""
        starts = self._starts
        i = bisect_right(starts, t0) - 1  # starts[i] <= t0 < starts[i + 1]
        if i == len(starts) - 1:  # after the end
            return 0.0
        if i >= 0 and t1 <= starts[i + 1]:  # within one segment
            return (t1 - t0) * self._omega_list[i]
        edges = np.clip(self.starts, t0, t1)
        return float(np.diff(edges) @ self._omegas) if self._omegas.size else 0.0

    def _interval_offsets(self, N: int, T: float) -> np.ndarray:
        """``T k``, ``k = 0 .. N``: the interval ends of a horizon from its start."""
        key = (N, T)
        out = self._offsets.get(key)
        if out is None:
            out = self._offsets[key] = T * np.arange(N + 1)
            out.setflags(write=False)
        return out

    def horizon(self, t: float, yaw: float, N: int, T: float, rotation: bool = False):
        """``θ_{k+1}`` (N,), velocity references (N, 2), position references (N, 2) of the
        intervals ``[t + kT, t + (k+1)T]``, and their mean angular velocities ``ω_k`` (N,);
        with ``rotation`` also ``[cos θ_{k+1}, sin θ_{k+1}]`` (N, 2) (what turns the horizon's
        vectors to the world)."""
        grid = self.horizons(np.array([float(t)]), np.array([float(yaw)]), N, T)
        return row(grid, 0, rotation)

    def horizons(self, times: np.ndarray, yaws: np.ndarray, N: int, T: float) -> tuple[np.ndarray, ...]:
        """The horizons from each of ``times`` (K,) at the headings ``yaws`` (K,): ``θ``, ``ω``,
        ``e^{iθ}``, the velocity and position references as complex numbers, each ``(K, N)``."""
        K = times.size
        ends = times[:, None] + self._interval_offsets(N, T)
        a, b = ends[:, :-1].ravel(), ends[:, 1:].ravel()
        # ω_k = ∫ ω dt / T over the interval: an interval inside segment j turns (b - a) ω_j
        first = self.starts.searchsorted(a, "right") - 1  # starts[j] <= a < starts[j + 1]
        turned = (b - a) * self._omega_of[first]
        cut = np.flatnonzero(self.starts.searchsorted(b, "left") - 1 > first)  # intervals across a segment's start
        if cut.size:
            parts = np.diff(np.clip(self.starts, a[cut, None], b[cut, None]), axis=1)  # the time in each segment
            turned[cut] = (parts * self._omegas).sum(axis=1)
        omegas = (turned / T).reshape(K, N)
        thetas = yaws[:, None] + (omegas * T).cumsum(axis=1)
        z = np.exp(1j * thetas)  # cos θ + i sin θ
        # velocity R(θ_{k+1}) v of the segment active at each interval's start; the commanded path at its end
        vel = z * self._velocity_c[self._indices(a)].reshape(K, N)
        return thetas, omegas, z, vel, self._paths(b).reshape(K, N)


def row(grid: tuple[np.ndarray, ...], j: int, rotation: bool):
    """Horizon ``j`` of :meth:`MotionPlan.horizons` as :meth:`MotionPlan.horizon` gives it."""
    thetas, omegas, z, vel, pos = grid
    N = thetas.shape[1]
    out = thetas[j], vel[j].view(float).reshape(N, 2), pos[j].view(float).reshape(N, 2), omegas[j]
    return out + (z[j].view(float).reshape(N, 2),) if rotation else out


class Horizons:
    """The horizons of a run's control steps, every ``Ts_ms`` from the heading each starts
    at, made many steps at a time: the motion is known before the run, and so are the
    headings the steps will start from (the plan's commanded turns,
    :meth:`MotionPlan.turned`, as the model advances them).  The first call makes the
    horizons of the whole motion (up to ``most`` bytes of them), later ones ``chunk`` steps;
    a step whose time or heading is not the one foreseen gets its own."""

    def __init__(self, plan: MotionPlan, N: int, T: float, Ts_ms: int, chunk: int = 32, most: int = 1 << 22) -> None:
        self.plan, self.N, self.T, self.Ts_ms, self.chunk = plan, N, T, Ts_ms, chunk
        self._first = max(chunk, most // (64 * N))  # θ, ω, e^{iθ}, velocity and position: 64 bytes an interval
        self._t0_ms: int | None = None
        self._yaws: list[float] = []
        self._grid: tuple[np.ndarray, ...] = ()
        self._rows: tuple[np.ndarray, ...] = ()  # the grid as :func:`row` gives its rows, (K, N[, 2]) each

    def horizon(self, t_ms: int, yaw: float) -> tuple[tuple[np.ndarray, ...], int]:
        """The horizon at ``t = t_ms / 1000`` from ``yaw``: the horizons it was made with
        (:meth:`MotionPlan.horizons`) and its row there (:func:`row`)."""
        if self._t0_ms is not None:
            j, r = divmod(t_ms - self._t0_ms, self.Ts_ms)
            if not r and 0 <= j < len(self._yaws) and self._yaws[j] == yaw:
                return self._grid, j
        self._fill(t_ms, yaw)
        return self._grid, 0

    def row(self, t_ms: int, yaw: float) -> tuple[np.ndarray, ...]:
        """``row(*self.horizon(t_ms, yaw), True)`` (the same arrays' views), one index per array."""
        grid, j = self.horizon(t_ms, yaw)
        return tuple([a[j] for a in self._rows])

    def _fill(self, t_ms: int, yaw: float) -> None:
        plan, Ts, step = self.plan, self.Ts_ms / 1000, self.Ts_ms
        count = self.chunk
        if self._t0_ms is None:  # the first: to the end of the motion
            count = min(max(count, -(-(round(plan.duration * 1000) - t_ms) // step)), self._first)
        times = [(t_ms + j * step) / 1000 for j in range(count)]
        yaws = [float(yaw)]
        for t in times[:-1]:
            yaws.append(yaws[-1] + plan.turned(t, t + Ts))
        self._t0_ms, self._yaws = t_ms, yaws
        self._grid = thetas, omegas, z, vel, pos = plan.horizons(np.array(times), np.array(yaws), self.N, self.T)
        pairs = lambda a: a.view(float).reshape(len(times), self.N, 2)  # noqa: E731  (complex as [re, im])
        self._rows = (thetas, pairs(vel), pairs(pos), omegas, pairs(z))
