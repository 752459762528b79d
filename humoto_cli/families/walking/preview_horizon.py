"""Preview horizon of the walking MPC (Humoto's ``PreviewHorizon``, manual Part II 2.1).

From the stance state machine: the walk states covering ``N`` sampling intervals (orientation
``θ``, the CoM velocity reference rotated into the world, CoP and footstep bounds), then the
``N`` intervals themselves:

* the first interval is what remains of the current sampling interval: the remainder of the
  current stance modulo ``T`` (or ``T`` when it divides evenly); if the current stance is a
  TDS, the rest of the TDS;
* every TDS inside the horizon is one interval of its own length (``tds_sampling_ms``) and
  introduces one *variable footstep*; the intervals after it belong to the next stance;
* the CoM velocity reference of an interval is the one of the stance that opened its run of
  intervals (the TDS before a single support passes its own reference on).

Orientations (yaw, rad) are predetermined to keep the problem linear (2.1): a single support
keeps the yaw of its foot; a TDS before a single support that follows another one turns that
foot by ``yaw_increment`` relative to the other foot; the final DS takes the yaw of the last
support foot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .feet import Bounds, FootParameters, rotation
from .stance_fsm import Stance, StanceFSM, StanceSubType, StanceType


@dataclass(frozen=True)
class WalkReferences:
    """CoM velocity references (m/s) in the local frame of each stance."""

    com_velocity: np.ndarray  # single supports and TDS
    first_stance_com_velocity: np.ndarray  # the initial DS
    last_stance_com_velocity: np.ndarray  # the final DS (and the TDS before it)


@dataclass(frozen=True)
class WalkState:
    stance: Stance
    yaw: float
    velocity: np.ndarray  # reference in the world frame: R(yaw) v_local
    cop_bounds: Bounds | None  # in the support frame (None for a TDS: it uses the next stance's)
    step_bounds: Bounds | None  # of the footstep that starts this stance, in the preceding frame

    @property
    def type(self) -> StanceType:
        return self.stance.type


@dataclass(frozen=True)
class Interval:
    T_ms: int
    state: int  # index of the walk state whose support holds the CoP at the interval's end
    velocity: np.ndarray  # CoM velocity reference (world frame)

    @property
    def T(self) -> float:
        return self.T_ms / 1000.0


@dataclass(frozen=True)
class PreviewHorizon:
    states: list[WalkState]
    intervals: list[Interval]
    variable_steps: list[int]  # interval index of each variable footstep (its TDS)

    @property
    def M(self) -> int:
        return len(self.variable_steps)

    def interval_state(self, k: int) -> WalkState:
        return self.states[self.intervals[k].state]

    def step_state(self, j: int) -> WalkState:
        """The stance that variable footstep ``j`` starts."""
        return self.interval_state(self.variable_steps[j])

    def step_frames(self) -> list[float]:
        """Yaw of the frame each variable footstep is expressed in (the preceding support)."""
        return [s.yaw for s in self.states[:-1] if s.type is not StanceType.TDS][: self.M]


def _step_bounds(stance: Stance, feet: FootParameters) -> Bounds:
    if stance.subtype is StanceSubType.FIRST:
        z = np.zeros(2)
        return z, z.copy()
    prev = stance.previous_non_tds
    if stance.type in (StanceType.LSS, StanceType.RSS):
        left = stance.type is StanceType.LSS
        other = StanceType.RSS if left else StanceType.LSS
        if prev is StanceType.DS:
            return feet.fixed_bounds(left)
        if prev is other:
            return feet.step_bounds(left)
    elif stance.type is StanceType.DS and prev in (StanceType.LSS, StanceType.RSS):
        # the final ADS, seen from the last support foot: on the side of the other foot
        return feet.fixed_bounds(left=prev is StanceType.RSS)
    raise ValueError(f"unexpected stance sequence: {stance.type.value} after {prev}")


def walk_states(stances: list[Stance], feet: FootParameters, left_yaw: float, right_yaw: float,
                refs: WalkReferences, yaw_increment: float) -> list[WalkState]:
    lss, rss = left_yaw, right_yaw
    ds = (lss + rss) / 2
    out = []
    for i, st in enumerate(stances):
        if st.type is StanceType.LSS:
            yaw, v = lss, refs.com_velocity
        elif st.type is StanceType.RSS:
            yaw, v = rss, refs.com_velocity
        elif st.type is StanceType.DS:
            yaw = ds
            v = refs.first_stance_com_velocity if st.subtype is StanceSubType.FIRST else refs.last_stance_com_velocity
        else:  # TDS: orientation of the coming stance
            yaw, v = ds, refs.com_velocity
            nxt, prev = stances[i + 1].type, st.previous_non_tds
            if prev is not StanceType.DS and nxt is StanceType.RSS:
                rss = yaw = lss + yaw_increment
            if prev is not StanceType.DS and nxt is StanceType.LSS:
                lss = yaw = rss + yaw_increment
            if nxt is StanceType.DS:
                v = refs.last_stance_com_velocity
                yaw = ds = rss if prev is StanceType.RSS else lss
        tds = st.type is StanceType.TDS
        out.append(WalkState(st, yaw, rotation(yaw) @ np.asarray(v, dtype=float),
                             None if tds else feet.cop_bounds(st.type is StanceType.DS),
                             None if tds else _step_bounds(st, feet)))
    return out


def preview_horizon(fsm: StanceFSM, feet: FootParameters, left_yaw: float, right_yaw: float,
                    refs: WalkReferences, yaw_increment: float, N: int, T_ms: int,
                    tds_sampling_ms: int) -> PreviewHorizon | None:
    """The horizon of ``N`` intervals of ``T_ms``; ``None`` when the walk has ended (the final
    DS cannot fill it)."""
    stances = fsm.preview(N * T_ms)
    if stances is None:
        return None
    for st in stances:
        if (st.type is StanceType.TDS and st.total_ms not in (0, tds_sampling_ms)) or \
                (st.type is not StanceType.TDS and st.total_ms % T_ms):
            raise ValueError(f"preview horizon: a {st.type.value} of {st.total_ms} ms is not a multiple of the "
                             f"sampling interval {T_ms} ms (a TDS must last one TDS interval, {tds_sampling_ms} ms)")
    states = walk_states(stances, feet, left_yaw, right_yaw, refs, yaw_increment)
    intervals: list[Interval] = []
    variable: list[int] = []
    w = 0
    while len(intervals) < N:
        state = states[w]
        velocity = state.velocity
        if w == 0 and state.type is StanceType.TDS:  # the rest of the current TDS
            T_first = state.stance.duration_ms
            w += 1
            runs = states[w].stance.duration_ms // T_ms
        elif w == 0:  # the rest of the current sampling interval
            rest, runs = state.stance.duration_ms % T_ms, state.stance.duration_ms // T_ms
            T_first = rest if rest else T_ms
            runs -= 0 if rest else 1
        else:
            if state.type is not StanceType.TDS:
                raise ValueError("preview horizon: a stance follows another without a TDS")
            variable.append(len(intervals))
            T_first = tds_sampling_ms
            w += 1
            runs = states[w].stance.duration_ms // T_ms
        intervals.append(Interval(T_first, w, velocity))
        intervals.extend([Interval(T_ms, w, velocity)] * min(runs, N - len(intervals)))
        w += 1
    return PreviewHorizon(states, intervals[:N], variable)
