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

from collections import OrderedDict
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from typing import Callable

import numpy as np

from .feet import Bounds, FootParameters, rotation
from .stance_fsm import GaitTiming, Stance, StanceFSM, StanceSubType, StanceType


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
    #: what a model derives from the horizon (its condensed matrices), by the model's key
    derived: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def M(self) -> int:
        return len(self.variable_steps)

    def derive(self, key, make: Callable[[], object]):
        """``derived[key]``, made by ``make()`` the first time it is asked for."""
        made = self.derived.get(key)
        if made is None:
            made = self.derived[key] = make()
        return made

    def interval_state(self, k: int) -> WalkState:
        return self.states[self.intervals[k].state]

    def step_state(self, j: int) -> WalkState:
        """The stance that variable footstep ``j`` starts."""
        return self.interval_state(self.variable_steps[j])

    def step_frames(self) -> list[float]:
        """Yaw of the frame each variable footstep is expressed in (the preceding support)."""
        return [s.yaw for s in self.states[:-1] if s.type is not StanceType.TDS][: self.M]

    # -- what the condensed model of a horizon depends on, made once per horizon ---------------
    @cached_property
    def shape(self) -> tuple[tuple[int, ...], tuple[int, ...], tuple[float, ...], tuple[float, ...]]:
        """The interval lengths (ms), the intervals of the variable footsteps, the yaw of each
        interval's support and of each footstep's frame: everything the matrices of the
        condensed model depend on besides ``ω`` (the key of their cache)."""
        return (tuple(iv.T_ms for iv in self.intervals), tuple(self.variable_steps),
                tuple(self.states[iv.state].yaw for iv in self.intervals), tuple(self.step_frames()))

    @cached_property
    def bounds(self) -> dict[str, np.ndarray]:
        """The CoM velocity reference of each interval (world, ``walk_velocity``), the CoP
        bounds of each interval in its support frame (``cop_lower`` / ``cop_upper``), those of
        each footstep in the preceding footstep's frame (``step_lower`` / ``step_upper``)
        and the fixed footsteps (``step_fixed``: x at the longest step, y at the inner bound,
        the original's Hierarchy01); read-only."""
        N, M = len(self.intervals), self.M
        cop_b = [self.interval_state(k).cop_bounds for k in range(N)]
        step_b = [self.step_state(j).step_bounds for j in range(M)]
        out = {"walk_velocity": np.concatenate([iv.velocity for iv in self.intervals]),
               "cop_lower": np.concatenate([b[0] for b in cop_b]), "cop_upper": np.concatenate([b[1] for b in cop_b]),
               "step_lower": np.concatenate([b[0] for b in step_b]) if M else np.zeros(0),
               "step_upper": np.concatenate([b[1] for b in step_b]) if M else np.zeros(0),
               "step_fixed": np.array([[hi[0], lo[1] if abs(lo[1]) <= abs(hi[1]) else hi[1]]
                                       for lo, hi in step_b]).ravel() if M else np.zeros(0)}
        for a in out.values():
            a.setflags(write=False)
        return out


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
                refs: WalkReferences, yaw_increment: float, memo: dict | None = None,
                refs_key: tuple | None = None) -> list[WalkState]:
    """The walk state of each stance.  What a state holds besides its stance depends only on
    the sequence of stance types (with their subtypes and previous stances), the feet's yaws
    and the references: with a ``memo`` (and the references' ``refs_key``) that part is made
    once per such sequence (a walk's sequences repeat at every control step of a stance)."""
    if memo is None:
        return [WalkState(st, *part) for st, part in zip(stances, _state_parts(stances, feet, left_yaw, right_yaw, refs, yaw_increment))]
    key = (tuple([(st.type, st.subtype, st.previous_non_tds) for st in stances]), left_yaw, right_yaw, refs_key)
    parts = memo.get(key)
    if parts is None:
        parts = memo[key] = _state_parts(stances, feet, left_yaw, right_yaw, refs, yaw_increment)
    return [WalkState(st, *part) for st, part in zip(stances, parts)]


def _state_parts(stances: list[Stance], feet: FootParameters, left_yaw: float, right_yaw: float,
                 refs: WalkReferences, yaw_increment: float) -> list[tuple]:
    """Each stance's ``(yaw, velocity, cop_bounds, step_bounds)`` of :class:`WalkState` (the
    velocity read-only)."""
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
        velocity = rotation(yaw) @ np.asarray(v, dtype=float)
        velocity.setflags(write=False)
        out.append((yaw, velocity, None if tds else feet.cop_bounds(st.type is StanceType.DS),
                    None if tds else _step_bounds(st, feet)))
    return out


def _bytes(v) -> bytes:
    return np.asarray(v, dtype=float).tobytes()


class PreviewCache:
    """The horizons of the walks of one gait ``timing`` (and foot geometry, yaw increment,
    ``N``, ``T``, TDS interval), by the state of the stance machine, the feet's yaws and the
    references (a horizon is a function of these alone): a walk's horizons repeat from one
    footstep to the next and between runs, each is made once.  The steps left matter only
    when they run out inside the horizon, so they enter the key capped at more than a
    horizon can count.  At most ``size`` horizons are kept (the least recently used dropped)."""

    def __init__(self, feet: FootParameters, timing: GaitTiming, yaw_increment: float, N: int, T_ms: int,
                 tds_sampling_ms: int, size: int = 256) -> None:
        self.args = (feet, yaw_increment, N, T_ms, tds_sampling_ms)
        self.timing = timing
        # a step is counted where a TDS gives way to a single support: these instants lie at
        # least ss + tds apart, inside the horizon or (the stance after a TDS that ends it) up to
        # one TDS after, so a horizon counts at most (D + tds) // (ss + tds) + 1 of them
        self.cap = (N * T_ms + timing.tds_ms) // (timing.ss_ms + timing.tds_ms) + 2
        self.size = size
        self.kept: OrderedDict[tuple, PreviewHorizon | None] = OrderedDict()
        self.states: dict[tuple, list] = {}  # walk_states' memo (a walk has a few tens of stance sequences)
        self._refs: WalkReferences | None = None  # the last references seen, and their part of the key
        self._refs_key: tuple = ()

    def __call__(self, fsm: StanceFSM, left_yaw: float, right_yaw: float, refs: WalkReferences) -> PreviewHorizon | None:
        feet, yaw_increment, N, T_ms, tds = self.args
        if fsm.timing is not self.timing and fsm.timing != self.timing:
            raise ValueError("a stance machine of another gait timing")
        cap = self.cap
        if refs is not self._refs:  # constant references are one object: their key is made once
            self._refs, self._refs_key = refs, (_bytes(refs.com_velocity), _bytes(refs.first_stance_com_velocity),
                                                _bytes(refs.last_stance_com_velocity))
        key = (fsm.type, fsm.subtype, fsm.time_ms, fsm.duration_ms, min(fsm.steps_left, cap), fsm.previous_non_ds,
               fsm.previous_non_tds, left_yaw, right_yaw, self._refs_key)
        try:
            made = self.kept[key]
        except KeyError:
            if len(self.states) > self.size:
                self.states.clear()
            made = self.kept[key] = preview_horizon(fsm, feet, left_yaw, right_yaw, refs, yaw_increment, N, T_ms, tds,
                                                    self.states, self._refs_key)
            if len(self.kept) > self.size:
                self.kept.popitem(last=False)
            return made
        self.kept.move_to_end(key)
        return made


@lru_cache(maxsize=16)
def preview_cache(feet: FootParameters, timing: GaitTiming, yaw_increment: float, N: int, T_ms: int,
                  tds_sampling_ms: int) -> PreviewCache:
    """The :class:`PreviewCache` of one gait, shared by its runs."""
    return PreviewCache(feet, timing, yaw_increment, N, T_ms, tds_sampling_ms)


def preview_horizon(fsm: StanceFSM, feet: FootParameters, left_yaw: float, right_yaw: float,
                    refs: WalkReferences, yaw_increment: float, N: int, T_ms: int,
                    tds_sampling_ms: int, memo: dict | None = None, refs_key: tuple | None = None) -> PreviewHorizon | None:
    """The horizon of ``N`` intervals of ``T_ms``; ``None`` when the walk has ended (the final
    DS cannot fill it).  ``memo``, ``refs_key``: see :func:`walk_states`."""
    stances = fsm.preview(N * T_ms)
    if stances is None:
        return None
    for st in stances:
        if (st.type is StanceType.TDS and st.total_ms not in (0, tds_sampling_ms)) or \
                (st.type is not StanceType.TDS and st.total_ms % T_ms):
            raise ValueError(f"preview horizon: a {st.type.value} of {st.total_ms} ms is not a multiple of the "
                             f"sampling interval {T_ms} ms (a TDS must last one TDS interval, {tds_sampling_ms} ms)")
    states = walk_states(stances, feet, left_yaw, right_yaw, refs, yaw_increment, memo, refs_key)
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
