"""Stance finite state machine of walking (Humoto's ``StanceFiniteStateMachine``).

Stances: ``DS`` (aligned double support: the first and the last stance), ``LSS`` / ``RSS``
(left / right single support: the named foot supports, the other swings) and ``TDS``
(transitional double support between two stances).  The sequence is::

    first stance (DS, or an SS) -> TDS -> SS -> TDS -> SS ... (num_steps SS) -> TDS -> last DS

Times are integer milliseconds, so that the remainders of the preview horizon are exact
(the specs give seconds; :mod:`humoto_cli.spec.mpc` converts and checks them).  A DS that is
the last stance is repeated forever; :meth:`StanceFSM.preview` reports that the final DS
cannot fill a preview (the run is over) by returning ``None``.
"""

from __future__ import annotations

import copy
import enum
from dataclasses import dataclass, replace


class StanceType(str, enum.Enum):
    DS = "ds"
    LSS = "lss"
    RSS = "rss"
    TDS = "tds"


class StanceSubType(str, enum.Enum):
    FIRST = "first"
    INTERMEDIATE = "intermediate"
    LAST = "last"


@dataclass(frozen=True)
class GaitTiming:
    """Durations (ms) and the step plan of the state machine.

    ``first_ss`` is the first single support (``RSS``: the right foot supports, the left foot
    makes the first step), or ``None`` for no steps at all (standing)."""

    ss_ms: int = 700
    tds_ms: int = 100
    first_stance_ms: int = 300
    last_stance_ms: int = 2900
    num_steps: int = 7
    first_stance: StanceType = StanceType.DS
    first_ss: StanceType | None = StanceType.RSS

    def duration(self, stance: StanceType) -> int:
        """Duration of a stance entered after the first one."""
        return {StanceType.DS: self.last_stance_ms, StanceType.TDS: self.tds_ms}.get(stance, self.ss_ms)


@dataclass(frozen=True)
class Stance:
    """One stance of a (previewed) sequence: ``duration_ms`` is what is left of it (in a
    preview: what falls inside the preview), ``total_ms`` its full length."""

    type: StanceType
    subtype: StanceSubType
    duration_ms: int
    total_ms: int
    previous_non_ds: StanceType | None  # last SS before (for a DS: the SS that the walk "comes from")
    previous_non_tds: StanceType | None  # last stance before that is not a TDS


class StanceFSM:
    """The current stance and the time spent in it; :meth:`shift_time` advances it."""

    def __init__(self, timing: GaitTiming) -> None:
        if timing.num_steps == 1:
            raise ValueError("the stance state machine does not support exactly one step")
        if timing.first_stance not in (StanceType.DS, StanceType.LSS, StanceType.RSS):
            raise ValueError("the first stance is DS, LSS or RSS")
        self.timing = timing
        self.steps_left = timing.num_steps  # single supports until the last DS
        self.time_ms = 0  # time spent in the current stance
        self.tds_started = False  # True right after a shift into a new stance (until time passes)
        self.type = timing.first_stance
        self.subtype = StanceSubType.FIRST
        self.duration_ms = timing.first_stance_ms
        self.previous_non_tds: StanceType | None = None
        if self.type is StanceType.DS:
            if timing.first_ss is None:
                self.previous_non_ds = None
                self.steps_left = 0
            else:  # the DS "comes from" the SS opposite to the first one
                self.previous_non_ds = StanceType.LSS if timing.first_ss is StanceType.RSS else StanceType.RSS
        else:
            self.previous_non_ds = self.type

    def copy(self) -> StanceFSM:
        return copy.copy(self)

    @property
    def stance(self) -> Stance:
        return Stance(self.type, self.subtype, self.duration_ms - self.time_ms, self.duration_ms,
                      self.previous_non_ds, self.previous_non_tds)

    def shift_stance(self) -> None:
        """Enter the next stance."""
        self.tds_started = True
        self.subtype = StanceSubType.INTERMEDIATE
        self.time_ms = 0
        t = self.timing
        if self.type in (StanceType.LSS, StanceType.RSS):
            self.previous_non_ds = self.previous_non_tds = self.type
            self.type, self.duration_ms = StanceType.TDS, t.tds_ms
        elif self.type is StanceType.TDS:
            self.tds_started = False
            if self.steps_left == 0:
                self.subtype = StanceSubType.LAST
                self.type, self.duration_ms = StanceType.DS, t.duration(StanceType.DS)
            else:
                self.steps_left -= 1
                if self.previous_non_ds is StanceType.LSS:
                    self.type = StanceType.RSS
                elif self.previous_non_ds is StanceType.RSS:
                    self.type = StanceType.LSS
                else:
                    raise RuntimeError("stance state machine: a TDS with no preceding single support")
                self.duration_ms = t.ss_ms
        else:  # DS
            self.previous_non_tds = StanceType.DS
            if self.steps_left == 0:
                self.type, self.duration_ms = StanceType.DS, t.duration(StanceType.DS)
            else:
                self.type, self.duration_ms = StanceType.TDS, t.tds_ms

    def shift_time(self, dt_ms: int) -> None:
        """Advance by ``dt_ms``; a stance that ends exactly now is left."""
        left = dt_ms
        while left > 0:
            self.tds_started = False
            if self.time_ms + left < self.duration_ms:
                self.time_ms += left
                left = 0
            else:
                left -= self.duration_ms - self.time_ms
                self.shift_stance()

    def next_stance(self) -> StanceType:
        """The type of the stance :meth:`shift_stance` would enter."""
        if self.type in (StanceType.LSS, StanceType.RSS):
            return StanceType.TDS
        if self.type is StanceType.TDS:
            if self.steps_left == 0:
                return StanceType.DS
            if self.previous_non_ds is StanceType.LSS:
                return StanceType.RSS
            if self.previous_non_ds is StanceType.RSS:
                return StanceType.LSS
            raise RuntimeError("stance state machine: a TDS with no preceding single support")
        return StanceType.DS if self.steps_left == 0 else StanceType.TDS

    def preview(self, duration_ms: int) -> list[Stance] | None:
        """The stances covering the next ``duration_ms``, each with the part of it inside the
        preview; ``None`` when the last DS cannot cover the preview (the walk is over).  A
        preview that ends in a TDS gets the stance after it appended with duration 0 (the
        footstep of that TDS needs its bounds)."""
        fsm = self.copy()
        out: list[Stance] = []
        left = duration_ms
        while left > 0:
            s = Stance(fsm.type, fsm.subtype, min(fsm.duration_ms - fsm.time_ms, left), fsm.duration_ms,
                       fsm.previous_non_ds, fsm.previous_non_tds)
            if fsm.time_ms + left <= fsm.duration_ms:
                left = 0
            else:
                left -= fsm.duration_ms - fsm.time_ms
                if fsm.steps_left == 0 and fsm.type is StanceType.DS:
                    return None
                fsm.shift_stance()
            out.append(s)
        if out[-1].type is StanceType.TDS:
            if fsm.type is StanceType.TDS:
                fsm.shift_stance()
            out.append(replace(fsm.stance, duration_ms=0, total_ms=0))
        return out
