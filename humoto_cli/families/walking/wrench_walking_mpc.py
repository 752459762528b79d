"""WPG v.03 (manual Part II ch.3): the walking MPC with an external wrench at the CoM.

Equations of motion with the contact forces ``f_i`` at ``p_i`` and an external wrench
``h = (f, n)`` on the robot at its CoM (``n`` the moment about the CoM), world axes, ``g`` the
upward gravity vector ``(0, 0, g)`` (3.1)-(3.2)::

    m (c̈ + g) = f + Σ f_i,      L̇ = n + Σ (p_i - c) × f_i.

With a flat ground, ``c̈^z = 0`` and ``L̇ = 0`` the CoP ``z = Σ f_i^z p_i / Σ f_i^z`` is (3.8)::

    z = c - (c^z/g) (m g / (m g - f^z)) c̈ - S n^{xy} / (m g - f^z) + c^z f^{xy} / (m g - f^z),

``S = [[0, -1], [1, 0]]`` (3.6); per axis (3.10), (3.19) with ``F = (n^y, f^x, n^x, f^y)``::

    z_k = D_k ĉ_k + G_k F_k,   D_k = I_2 ⊗ [1, 0, -m g / ((m g - f^z_k) ω²)],
    G_k = 1/(m g - f^z_k) [[1, c^z, 0, 0], [0, 0, -1, c^z]],   ω² = g / c^z.

(The derivation of (3.5)-(3.8) checks; (3.18) prints ``T`` for ``T_k`` in ``B``.)

Decision vector ``X = [C⃛; P]`` (3.30) — CoM jerks of the ``N`` intervals and the variable
footsteps — or ``[C⃛; P; F̂]`` when the wrench is a decision variable (the leader, 3.52-3.53).
The CoM is the jerk-controlled triple integrator condensed over the preview (3.21), the CoP at
the end of each interval ``Ẑ = O_x ĉ_0 + O_u C⃛ + O_f F̂`` (3.22) with ``O_x = D̄ U_x``,
``O_u = D̄ U_u``, ``O_f = diag(G_k)``, and in the support frames (3.31)
``Z = diag(R_k)ᵀ (Ẑ - V P - V_0 p_0)``.

The wrench of the horizon (:class:`WrenchForecast`) is known numbers (a prediction, 3.40-3.41)
plus, for an object whose offset follows the predicted CoM (3.47)-(3.49), a term linear in
``X``: with the object's world position ``o_k`` and ``f = (0, 0, -m_o g)`` the moment about the
CoM is ``n = (o_k - c_k) × f``, i.e. ``n^y = m_o g (o^x_k - c^x_k)``,
``n^x = -m_o g (o^y_k - c^y_k)``.  Manual sign: (3.44) and (3.49) write ``f^z = +m_o g`` and
the moments with the opposite signs, the wrench the robot exerts on the object; on the robot
(the wrench of (3.1)-(3.2)) the weight of the object points down, so that ``m g - f^z`` is the
weight of robot and object together.  The code follows the physics.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ...mpc.condensing import condense
from ...mpc.kronecker import block_diag, block_kron
from ...mpc.triple_integrator import integrate_jerk, jerk_matrices
from .preview_horizon import PreviewHorizon
from ...mpc.affine import INTERVAL, XY_INTERVALS, XY_STEPS, Affine, Expressions, Layout
from .point_mass import G
from .walking_mpc import COM_STATE, WalkingStep, _selections, footsteps_world, support_geometry, walk_bounds_and_references

_I2 = np.eye(2)
#: rows of F_k = (n^y, f^x, n^x, f^y) holding the force [f^x, f^y] and the moment [n^x, n^y]
FORCE_ROWS, TORQUE_ROWS = (1, 3), (2, 0)
#: the planar wrench of each interval's end, (n^y, f^x, n^x, f^y)
WRENCH = Layout(INTERVAL, 4, ("ny", "fx", "nx", "fy"))


def planar_terms(wrench: np.ndarray) -> np.ndarray:
    """``(n^y, f^x, n^x, f^y)`` of wrenches ``(f^x, f^y, f^z, n^x, n^y, n^z)`` (..., 6)."""
    w = np.asarray(wrench, dtype=float)
    return np.stack([w[..., 4], w[..., 0], w[..., 3], w[..., 1]], axis=-1)


def cop_matrices(mass: float, com_height: float, fz: float, g: float = G) -> tuple[np.ndarray, np.ndarray]:
    """``D`` (2x6) and ``G`` (2x4) of (3.19) for a vertical external force ``fz`` (N)."""
    support = mass * g - fz  # the vertical contact force
    if not support > 0:
        raise ValueError(f"the external force lifts the robot: m g - f^z = {support:g} N")
    D = np.kron(_I2, [[1.0, 0.0, -(com_height / g) * mass * g / support]])
    Gk = np.array([[1.0, com_height, 0.0, 0.0], [0.0, 0.0, -1.0, com_height]]) / support
    return D, Gk


def cop_of_state(cstate: np.ndarray, wrench: np.ndarray, mass: float, com_height: float, g: float = G) -> np.ndarray:
    """The CoP (3.8) of the CoM state ``[x ẋ ẍ y ẏ ÿ]`` under the wrench ``(f, n)`` (6,)."""
    D, Gk = cop_matrices(mass, com_height, float(wrench[2]), g)
    return D @ cstate + Gk @ planar_terms(wrench)


@dataclass(frozen=True)
class WrenchForecast:
    """The external wrench on the robot at the end of each interval ``k = 1..N``: the vertical
    force ``fz`` (N,), the planar terms ``planar`` (N, 4) known in advance, and optionally an
    object ``(mass, world positions (N, 2))`` whose moment follows the predicted CoM."""

    fz: np.ndarray
    planar: np.ndarray
    carried: tuple[float, np.ndarray] | None = None


@lru_cache(maxsize=256)
def _condensed(T_ms: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``I_2 ⊠ U_x``, ``I_2 ⊠ U_u`` of the jerk-controlled integrator over a pattern of
    interval lengths (3.21), cached: the pattern repeats between control steps."""
    parts = [jerk_matrices(T / 1000.0) for T in T_ms]
    Ux, Uu = condense([A for A, _ in parts], [B for _, B in parts])
    out = block_kron(_I2, Ux, (3, 3)), block_kron(_I2, Uu, (3, 1))
    for a in out:
        a.setflags(write=False)
    return out


def form_step(preview: PreviewHorizon, cstate: np.ndarray, com_height: float, support_position: np.ndarray,
              mass: float, forecast: WrenchForecast, decision_wrench: bool = False,
              path_start: np.ndarray | None = None, g: float = G) -> WalkingStep:
    """Condense WPG v.03 over ``preview`` from the CoM state ``cstate`` (6,), the current
    support position ``p_0`` (world) and the wrench ``forecast``.  ``path_start``: the
    reference path's position now (world), for the trajectory-tracking expressions."""
    N, M = len(preview.intervals), preview.M
    Ux2, Uu2 = _condensed(tuple(iv.T_ms for iv in preview.intervals))
    Ir, Rh_d, Rp_d = support_geometry(preview)
    p0 = np.asarray(support_position, dtype=float)
    c0 = np.asarray(cstate, dtype=float)
    nJ, nP, nW = 2 * N, 2 * M, (4 * N if decision_wrench else 0)
    n = nJ + nP + nW
    pos, vel, acc = _selections(N)
    mats = [cop_matrices(mass, com_height, fz, g) for fz in forecast.fz]
    Dbar, Gbar = block_diag([D for D, _ in mats]), block_diag([Gk for _, Gk in mats])

    def pad(M_j: np.ndarray, start: int) -> np.ndarray:
        out = np.zeros((M_j.shape[0], n))
        out[:, start:start + M_j.shape[1]] = M_j
        return out

    state = Affine(pad(Uu2, 0), Ux2 @ c0, COM_STATE)  # (3.21), (3.30)
    rows = lambda sel: state.rows(sel, XY_INTERVALS)  # noqa: E731

    def wrench(e) -> Affine:
        F = Affine(np.zeros((4 * N, n)), forecast.planar.ravel(), WRENCH)
        if forecast.carried is not None:  # (3.47)-(3.49): n^y = m g (o^x - c^x), n^x = -m g (o^y - c^y)
            m_o, obj = forecast.carried
            c = e["com_position"]
            W = np.zeros((4 * N, 2 * N))
            k = np.arange(N)
            W[4 * k, 2 * k], W[4 * k + 2, 2 * k + 1] = -m_o * g, m_o * g
            offset = np.zeros((N, 4))
            offset[:, 0], offset[:, 2] = m_o * g * obj[:, 0], -m_o * g * obj[:, 1]
            F = Affine(F.M + W @ c.M, F.m + W @ c.m + offset.ravel(), WRENCH)
        if decision_wrench:  # (3.52)
            F = F + e["wrench_decided"]
        return F

    def decided(e) -> Affine:
        if not decision_wrench:
            raise ValueError("the expression wrench_decided needs model.wrench: decision")
        return Affine(pad(np.eye(nW), nJ + nP), np.zeros(nW), WRENCH)

    def cop(e) -> Affine:  # (3.22)
        F = e["wrench"]
        return Affine(Dbar @ state.M + Gbar @ F.M, Dbar @ state.m + Gbar @ F.m, XY_INTERVALS)

    V = pad(block_kron(_I2, Ir, (1, 1)) @ Rp_d, nJ) if M else np.zeros((2 * N, n))

    def cop_local(e) -> Affine:  # (3.31)
        z = e["cop"]
        return Affine(Rh_d.T @ (z.M - V), Rh_d.T @ (z.m - np.tile(p0, N)), XY_INTERVALS)

    def planar_rows(which):
        idx = np.ravel(4 * np.arange(N)[:, None] + list(which))
        return lambda e: e["wrench"].rows(idx, XY_INTERVALS)

    references, regions = walk_bounds_and_references(preview)
    v_ref = references["walk_velocity"].reshape(N, 2)
    start = np.zeros(2) if path_start is None else np.asarray(path_start, dtype=float)
    c_ref = start + np.cumsum(np.array([iv.T for iv in preview.intervals])[:, None] * v_ref, axis=0)
    references["com_path"] = c_ref.ravel()
    references["wrench_fz"] = np.asarray(forecast.fz, dtype=float)  # the vertical force of each interval (not a task target)
    expressions = Expressions({
        "com_state": lambda e: state,
        "com_position": lambda e: rows(pos), "com_velocity": lambda e: rows(vel), "com_acceleration": lambda e: rows(acc),
        "com_jerk": lambda e: Affine(np.eye(nJ, n), np.zeros(nJ), XY_INTERVALS),
        "wrench": wrench, "wrench_decided": decided,
        "wrench_force": planar_rows(FORCE_ROWS), "wrench_torque": planar_rows(TORQUE_ROWS),
        "cop": cop, "cop_local": cop_local,
        "footsteps_local": lambda e: Affine(np.eye(nP, n, nJ), np.zeros(nP), XY_STEPS),
        "footsteps": lambda e: footsteps_world(Rp_d, p0, nJ, n),
        # the errors of (3.50): the reference path (world) and its velocity
        "com_position_error": lambda e: Affine(e["com_position"].M, e["com_position"].m - c_ref.ravel(), XY_INTERVALS),
        "com_velocity_error": lambda e: Affine(e["com_velocity"].M, e["com_velocity"].m - v_ref.ravel(), XY_INTERVALS),
    })
    variables, layouts = {"com_jerk": nJ, "footsteps": nP}, {"com_jerk": XY_INTERVALS, "footsteps": XY_STEPS}
    if decision_wrench:
        variables["wrench"], layouts["wrench"] = nW, WRENCH
    return WalkingStep(N, M, expressions, references, regions, float(np.sqrt(g / com_height)), variables, layouts, preview)


def advance(cstate: np.ndarray, jerk: np.ndarray, Ts: float) -> np.ndarray:
    """The CoM state after ``Ts`` s under the constant jerk ``[x, y]`` (3.14)."""
    return integrate_jerk(np.reshape(cstate, (2, 3)), np.asarray(jerk, dtype=float), Ts).ravel()
