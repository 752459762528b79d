"""The external wrench of a WPG v.03 run: measured at every control step from the
environment (a carried object, a partner), predicted over the horizon as the controller's
spec says (manual Part II 3.4-3.6), and what acts on the robot (with the leader's decided
wrench).  Wrenches ``(f, n)`` (6,) on the robot at its CoM, world axes, N and N·m."""

from __future__ import annotations

import numpy as np

from .wrench_walking_mpc import WrenchForecast, planar_terms
from .preview_horizon import PreviewHorizon
from .wrench import Environment, predict


class WrenchTracker:
    def __init__(self, env: Environment, prediction: str, object_offset: str, Ts: float) -> None:
        self.env = env
        self.prediction = prediction  # "constant" | "linear"
        self.object_offset = object_offset  # "constant" | "predicted_com"
        self.Ts = Ts
        self._previous: np.ndarray | None = None  # the partner's wrench one control period ago

    def partner(self, t: float, cstate: np.ndarray) -> np.ndarray:
        """The partner's wrench now (its profile and the damping of the CoM velocity)."""
        return self.env.partner(t, cstate[[1, 4]])

    def forecast(self, preview: PreviewHorizon, cstate: np.ndarray, partner_now: np.ndarray) -> WrenchForecast:
        """The wrench at the end of each interval: the partner's, constant (3.40) or at its
        measured rate (3.41); the object's, with its offset constant (3.46) or following the
        predicted CoM while the object moves at the reference velocity (3.47)-(3.49)."""
        # the times of the intervals' ends (s), once per horizon
        ends = preview.derive("ends", lambda: np.cumsum([iv.T for iv in preview.intervals]))
        slope = None
        if self.prediction == "linear" and self._previous is not None:
            slope = (partner_now - self._previous) / self.Ts
        h = predict(partner_now, slope, ends)
        fz = h[:, 2] - self.env.object_mass * self.env.gravity
        carried = None
        if self.env.object_mass > 0:
            if self.object_offset == "constant":
                h = h + self.env.object()
            else:
                v_ref = np.array([iv.velocity for iv in preview.intervals])
                start = cstate[[0, 3]] + self.env.object_offset[:2]
                carried = (self.env.object_mass, start + np.cumsum(np.array([iv.T for iv in preview.intervals])[:, None] * v_ref, axis=0))
        return WrenchForecast(fz, planar_terms(h), carried)

    def remember(self, partner_now: np.ndarray) -> None:
        self._previous = partner_now.copy()

    def acting(self, partner_now: np.ndarray, decided: np.ndarray | None) -> np.ndarray:
        """What acts on the robot now: the object, the partner and the leader's decision for
        the first interval (planar terms ``(n^y, f^x, n^x, f^y)``)."""
        h = self.env.object() + partner_now
        if decided is not None:
            h = h + np.array([decided[1], decided[3], 0.0, decided[2], decided[0], 0.0])
        return h


def wrenches(planar: np.ndarray, fz: np.ndarray) -> np.ndarray:
    """``(f, n)`` (K, 6) from planar terms (K, 4) and vertical forces (K,) (``n^z`` = 0)."""
    planar = np.asarray(planar).reshape(-1, 4)
    return np.column_stack([planar[:, 1], planar[:, 3], fz, planar[:, 2], planar[:, 0], np.zeros(len(fz))])
