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
from ...mpc.triple_integrator import jerk_matrices
from .preview_horizon import PreviewHorizon
from ...mpc.affine import INTERVAL, XY_INTERVALS, XY_STEPS, Affine, Expressions, Layout
from .point_mass import G
from .walking_mpc import COM_STATE, WalkingStep, _geometry, _repeat, _selections, footsteps_world, walk_bounds_and_references

_I2 = np.eye(2)
#: rows of F_k = (n^y, f^x, n^x, f^y) holding the force [f^x, f^y] and the moment [n^x, n^y]
FORCE_ROWS, TORQUE_ROWS = (1, 3), (2, 0)
#: the planar wrench of each interval's end, (n^y, f^x, n^x, f^y)
WRENCH = Layout(INTERVAL, 4, ("ny", "fx", "nx", "fy"))


_PLANAR = np.array([4, 0, 3, 1])  # the entries of (f, n) that are (n^y, f^x, n^x, f^y)


def planar_terms(wrench: np.ndarray) -> np.ndarray:
    """``(n^y, f^x, n^x, f^y)`` of wrenches ``(f^x, f^y, f^z, n^x, n^y, n^z)`` (..., 6)."""
    return np.asarray(wrench, dtype=float)[..., _PLANAR]


def cop_matrices(mass: float, com_height: float, fz: float, g: float = G) -> tuple[np.ndarray, np.ndarray]:
    """``D`` (2x6) and ``G`` (2x4) of (3.19) for a vertical external force ``fz`` (N)."""
    support = mass * g - fz  # the vertical contact force
    if not support > 0:
        raise ValueError(f"the external force lifts the robot: m g - f^z = {support:g} N")
    D = np.kron(_I2, [[1.0, 0.0, -(com_height / g) * mass * g / support]])
    Gk = np.array([[1.0, com_height, 0.0, 0.0], [0.0, 0.0, -1.0, com_height]]) / support
    return D, Gk


def cop_of_state(cstate: np.ndarray, wrench: np.ndarray, mass: float, com_height: float, g: float = G) -> np.ndarray:
    """The CoP (3.8) of the CoM state ``[x ẋ ẍ y ẏ ÿ]`` under the wrench ``(f, n)`` (6,):
    ``D c + G (n^y, f^x, n^x, f^y)`` of (3.19), on floats."""
    x, _, ax, y, _, ay = np.asarray(cstate, dtype=float).tolist()
    fx, fy, fz, nx, ny, _ = np.asarray(wrench, dtype=float).tolist()
    support = mass * g - fz  # the vertical contact force
    if not support > 0:
        raise ValueError(f"the external force lifts the robot: m g - f^z = {support:g} N")
    k = (com_height / g) * mass * g / support
    return np.array([x - k * ax + (ny + com_height * fx) / support, y - k * ay + (com_height * fy - nx) / support])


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


@dataclass(frozen=True)
class _Shape:
    """The matrices of one step's expressions (read-only) for a horizon of one
    :attr:`PreviewHorizon.shape`, the vertical forces of the forecast, the robot's mass and
    CoM height, whether the wrench is decided and the mass of an object following the CoM:
    the same objects at every step of that key, so that the program compiles its hierarchy
    once for them (:mod:`humoto_cli.spec.structure`); the offsets are made per step."""

    N: int
    M: int
    n: int
    g: float
    Ux2: np.ndarray  # I_2 ⊠ U_x (6N x 6)
    Dbar: np.ndarray  # diag(D_k) (2N x 6N)
    Gbar: np.ndarray  # diag(G_k) (2N x 4N)
    RhT: np.ndarray  # diag(R_k)ᵀ (2N x 2N)
    W: np.ndarray | None  # the object's moments of the CoM positions (4N x 2N), (3.47)-(3.49)
    matrices: dict[str, np.ndarray]
    zeros: dict[str, np.ndarray]  # the offsets of the expressions that are variables (zero)


@lru_cache(maxsize=256)
def _shape(shape: tuple, fz: tuple[float, ...], mass: float, com_height: float, g: float,
           decision_wrench: bool, carried_mass: float | None) -> _Shape:
    """The matrices of (3.21), (3.22), (3.31), (3.47)-(3.49), (3.52) and (2.3) (cached: a
    walk's horizons repeat from one footstep to the next, and the vertical force of a
    constant prediction with them)."""
    T_ms, variable_steps, yaws, frames = shape
    N, M = len(T_ms), len(variable_steps)
    Ux2, Uu2 = _condensed(T_ms)
    Ir, Rh_d, Rp_d = _geometry(N, variable_steps, yaws, frames)
    nJ, nP, nW = 2 * N, 2 * M, (4 * N if decision_wrench else 0)
    n = nJ + nP + nW
    pos, vel, acc = _selections(N)
    mats = [cop_matrices(mass, com_height, f, g) for f in fz]
    Dbar, Gbar = block_diag([D for D, _ in mats]), block_diag([Gk for _, Gk in mats])

    def pad(M_j: np.ndarray, start: int) -> np.ndarray:
        out = np.zeros((M_j.shape[0], n))
        out[:, start:start + M_j.shape[1]] = M_j
        return out

    state = pad(Uu2, 0)  # (3.21), (3.30)
    F = np.zeros((4 * N, n))
    W = None
    if carried_mass is not None:  # (3.47)-(3.49): n^y = m g (o^x - c^x), n^x = -m g (o^y - c^y)
        W = np.zeros((4 * N, 2 * N))
        k = np.arange(N)
        W[4 * k, 2 * k], W[4 * k + 2, 2 * k + 1] = -carried_mass * g, carried_mass * g
        F = F + W @ state[pos]
    decided = pad(np.eye(nW), nJ + nP)
    if decision_wrench:  # (3.52)
        F = F + decided
    cop = Dbar @ state + Gbar @ F  # (3.22)
    V = pad(block_kron(_I2, Ir, (1, 1)) @ Rp_d, nJ) if M else np.zeros((2 * N, n))
    force, torque = _planar_rows(N, FORCE_ROWS), _planar_rows(N, TORQUE_ROWS)
    matrices = {
        "com_state": state, "com_position": state[pos], "com_velocity": state[vel], "com_acceleration": state[acc],
        "com_jerk": np.eye(nJ, n), "wrench": F, "wrench_decided": decided,
        "wrench_force": F[force], "wrench_torque": F[torque],
        "cop": cop, "cop_local": Rh_d.T @ (cop - V),  # (3.31)
        "footsteps_local": np.eye(nP, n, nJ), "footsteps": footsteps_world(frames, np.zeros(2), nJ, n).M,
    }
    zeros = {"com_jerk": np.zeros(nJ), "wrench_decided": np.zeros(nW), "footsteps_local": np.zeros(nP)}
    RhT = np.ascontiguousarray(Rh_d.T)
    for a in (*matrices.values(), *zeros.values(), Dbar, Gbar, RhT, *(() if W is None else (W,))):
        a.setflags(write=False)
    return _Shape(N, M, n, g, Ux2, Dbar, Gbar, RhT, W, matrices, zeros)


class _Context:
    """What the expressions of one step share: its :class:`_Shape`, the CoM state ``c0``,
    the support ``p0``, the wrench forecast and the reference path and velocity."""

    __slots__ = ("S", "c0", "p0", "forecast", "c_ref", "v_ref", "decision")

    def __init__(self, S: _Shape, c0, p0, forecast: WrenchForecast, c_ref, v_ref, decision: bool) -> None:
        self.S, self.c0, self.p0, self.forecast, self.c_ref, self.v_ref = S, c0, p0, forecast, c_ref, v_ref
        self.decision = decision


def _of(name: str, offset, layout: Layout):
    """The factory of expression ``name``: its matrix of the step's shape, ``offset(e)``."""
    def made(e: Expressions) -> Affine:
        return Affine(e.context.S.matrices[name], offset(e), layout)
    return made


def _state_m(e):  # (3.21)
    x = e.context
    return x.S.Ux2 @ x.c0


def _rows_m(index: int):
    """The offset of the CoM positions (0), velocities (1) or accelerations (2)."""
    return lambda e: e["com_state"].m[_selections(e.context.S.N)[index]]


def _wrench_m(e):
    """The forecast's planar terms, with a carried object's moments about the predicted CoM."""
    x = e.context
    m = x.forecast.planar.ravel()
    if x.forecast.carried is not None:  # (3.47)-(3.49)
        m_o, obj = x.forecast.carried
        offset = np.zeros((x.S.N, 4))
        offset[:, 0], offset[:, 2] = m_o * x.S.g * obj[:, 0], -m_o * x.S.g * obj[:, 1]
        m = m + x.S.W @ e["com_position"].m + offset.ravel()
    return m


def _decided(e) -> Affine:
    if not e.context.decision:
        raise ValueError("the expression wrench_decided needs model.wrench: decision")
    return Affine(e.context.S.matrices["wrench_decided"], e.context.S.zeros["wrench_decided"], WRENCH)


@lru_cache(maxsize=64)
def _planar_rows(N: int, which: tuple[int, int]) -> np.ndarray:
    """The rows of the wrench ``F`` holding its entries ``which`` of every interval."""
    rows = np.ravel(4 * np.arange(N)[:, None] + list(which))
    rows.setflags(write=False)
    return rows


def _planar_m(which):
    """The offset of the wrench's forces or moments."""
    return lambda e: e["wrench"].m[_planar_rows(e.context.S.N, which)]


def _cop_m(e):  # (3.22)
    S = e.context.S
    return S.Dbar @ e["com_state"].m + S.Gbar @ e["wrench"].m


def _cop_local_m(e):  # (3.31)
    x = e.context
    return x.S.RhT @ (e["cop"].m - _repeat(x.p0, x.S.N))


def _zero(name: str, layout: Layout):
    """The factory of a variable block's expression (its offset zero)."""
    def made(e: Expressions) -> Affine:
        S = e.context.S
        return Affine(S.matrices[name], S.zeros[name], layout)
    return made


_FACTORIES = {
    "com_state": _of("com_state", _state_m, COM_STATE),
    "com_position": _of("com_position", _rows_m(0), XY_INTERVALS),
    "com_velocity": _of("com_velocity", _rows_m(1), XY_INTERVALS),
    "com_acceleration": _of("com_acceleration", _rows_m(2), XY_INTERVALS),
    "com_jerk": _zero("com_jerk", XY_INTERVALS),
    "wrench": _of("wrench", _wrench_m, WRENCH), "wrench_decided": _decided,
    "wrench_force": _of("wrench_force", _planar_m(FORCE_ROWS), XY_INTERVALS),
    "wrench_torque": _of("wrench_torque", _planar_m(TORQUE_ROWS), XY_INTERVALS),
    "cop": _of("cop", _cop_m, XY_INTERVALS), "cop_local": _of("cop_local", _cop_local_m, XY_INTERVALS),
    "footsteps_local": _zero("footsteps_local", XY_STEPS),
    "footsteps": _of("footsteps", lambda e: _repeat(e.context.p0, e.context.S.M), XY_STEPS),
    # the errors of (3.50): the reference path (world) and its velocity
    "com_position_error": _of("com_position", lambda e: e["com_position"].m - e.context.c_ref, XY_INTERVALS),
    "com_velocity_error": _of("com_velocity", lambda e: e["com_velocity"].m - e.context.v_ref, XY_INTERVALS),
}


def form_step(preview: PreviewHorizon, cstate: np.ndarray, com_height: float, support_position: np.ndarray,
              mass: float, forecast: WrenchForecast, decision_wrench: bool = False,
              path_start: np.ndarray | None = None, g: float = G) -> WalkingStep:
    """Condense WPG v.03 over ``preview`` from the CoM state ``cstate`` (6,), the current
    support position ``p_0`` (world) and the wrench ``forecast``.  ``path_start``: the
    reference path's position now (world), for the trajectory-tracking expressions."""
    carried = None if forecast.carried is None else float(forecast.carried[0])
    key = ("com_jerk", tuple(forecast.fz.tolist()), float(mass), float(com_height), float(g), bool(decision_wrench), carried)
    S = preview.derive(key, lambda: _shape(preview.shape, *key[1:]))
    N, M = S.N, S.M
    p0 = np.asarray(support_position, dtype=float)
    c0 = np.asarray(cstate, dtype=float)
    references, regions = walk_bounds_and_references(preview)
    v_ref = references["walk_velocity"]
    start = np.zeros(2) if path_start is None else np.asarray(path_start, dtype=float)
    c_ref = (start + _path(preview)).ravel()
    references["com_path"] = c_ref
    references["wrench_fz"] = np.asarray(forecast.fz, dtype=float)  # the vertical force of each interval (not a task target)
    expressions = Expressions(_FACTORIES, _Context(S, c0, p0, forecast, c_ref, v_ref, decision_wrench))
    variables, layouts = {"com_jerk": 2 * N, "footsteps": 2 * M}, {"com_jerk": XY_INTERVALS, "footsteps": XY_STEPS}
    if decision_wrench:
        variables["wrench"], layouts["wrench"] = 4 * N, WRENCH
    return WalkingStep(N, M, expressions, references, regions, float(np.sqrt(g / com_height)), variables, layouts, preview)


def _path(preview: PreviewHorizon) -> np.ndarray:
    """The reference path's displacement at each interval's end, ``Σ_k T_k v_k`` (N, 2),
    made once per horizon."""
    return preview.derive("path", lambda: np.cumsum(np.array([iv.T for iv in preview.intervals])[:, None]
                                                    * preview.bounds["walk_velocity"].reshape(-1, 2), axis=0))


def advance(cstate: np.ndarray, jerk: np.ndarray, Ts: float) -> np.ndarray:
    """The CoM state after ``Ts`` s under the constant jerk ``[x, y]`` (3.14), per axis
    ``x + T ẋ + T²/2 ẍ + T³/6 j``, ``ẋ + T ẍ + T²/2 j``, ``ẍ + T j`` on floats."""
    x, vx, ax, y, vy, ay = np.asarray(cstate, dtype=float).tolist()
    jx, jy = float(jerk[0]), float(jerk[1])
    T2, T3 = Ts * Ts / 2, Ts ** 3 / 6
    return np.array([x + Ts * vx + T2 * ax + T3 * jx, vx + Ts * ax + T2 * jx, ax + Ts * jx,
                     y + Ts * vy + T2 * ay + T3 * jy, vy + Ts * ay + T2 * jy, ay + Ts * jy])
