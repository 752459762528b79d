"""The walking MPC of WPG v.04 (manual Part II ch.2): condensed matrices and the named
expressions of one control step.

Decision vector ``chi = X = [Z; P]`` (2.18): ``Z`` the CoP at the end of each of the ``N``
intervals in the frame of its support (2.7), ``P`` the ``M`` variable footsteps, each in the
frame of the preceding footstep (2.2).  Model: the point mass controlled by the CoP position
(1.21)-(1.24), per axis ``ĉ_{k+1} = A_k ĉ_k + B_k z_{k+1}``, ``ż_k = D_k ĉ_k + E_k z_{k+1}``,
state ``[x ẋ ẍ y ẏ ÿ]`` (1.3) in metres and seconds.

Condensed (2.12)-(2.14) for one axis and lifted to both by ``I ⊠ ·`` (2.21)-(2.29)::

    Ĉ = S X + s,   S = [U_u R_h, (U_u I_R) R],     s = (U_u 1_N) p_0 + U_x ĉ_0   (2.18)
    Ż = S_ż X + s_ż,  with O_x, O_u in place of U_x, U_u                       (2.19)
    z (world) = R_h Z + V P + V_0,  V = (I_R ⊗ I) diag(R_{p_j})                 (2.9)
    footsteps (world) = (L ⊗ I) diag(R_{p_j}) P + 1_M ⊗ p_0                      (2.3)

``R_h = diag_k R(θ of interval k's support)``, ``R = diag_j R(θ of the frame of footstep
j)``, ``I_R`` the 0/1 matrix of (2.6), ``L`` lower triangular ones.  Manual typos: (2.27) and
(2.29) write ``U_x`` for ``O_x`` (the CoP velocity depends on ``ĉ_0`` through ``O_x``); (2.4)
labels its selection matrix ``I_fps`` twice; (2.5) names ``I_R ⊗ I`` as ``I_p ⊗ I``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..modules.preview_horizon import PreviewHorizon
from ..mpc.condensing import condense, condense_output
from ..mpc.kronecker import block_diag
from .affine import Affine
from .point_mass import G, cop_position_axis, omega, two_axes

Bounds2 = tuple[np.ndarray, np.ndarray]


def _two_axes(U: np.ndarray, p: int, q: int) -> np.ndarray:
    """``I_2 ⊠ U`` for ``U`` made of ``p x q`` blocks: each block becomes ``I_2 ⊗ block``."""
    R, C = U.shape[0] // p, U.shape[1] // q
    blocks = U.reshape(R, p, C, q)
    out = np.zeros((R, 2, p, C, 2, q))
    out[:, 0, :, :, 0, :] = blocks
    out[:, 1, :, :, 1, :] = blocks
    return out.reshape(R * 2 * p, C * 2 * q)


def _rotations(yaws) -> np.ndarray:
    c, s = np.cos(yaws), np.sin(yaws)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # (K, 2, 2)


@dataclass
class WalkingStep:
    """Everything one control step's tasks are built from."""

    N: int
    M: int
    expressions: dict[str, Affine]
    references: dict[str, np.ndarray]  # name -> per-row values
    regions: dict[str, Bounds2]  # name -> (lower, upper) per row
    Rh: np.ndarray  # (N, 2, 2) support rotations of the intervals
    omega: float

    @property
    def n(self) -> int:
        return 2 * (self.N + self.M)


@dataclass(frozen=True)
class _Condensed:
    """The condensed matrices of one pattern of interval lengths, both axes (2.21)-(2.29)."""

    Uu: np.ndarray  # one axis (3N x N), for U_u I_R
    Ou: np.ndarray  # one axis (N x N)
    Uu2: np.ndarray  # I ⊠ U_u (6N x 2N)
    Ux2: np.ndarray  # I ⊠ U_x (6N x 6)
    Uu1: np.ndarray  # I ⊠ (U_u 1_N) (6N x 2)
    Ou2: np.ndarray
    Ox2: np.ndarray
    Ou1: np.ndarray


@lru_cache(maxsize=256)
def _condensed(T_ms: tuple[int, ...], w: float) -> _Condensed:
    """Cached: the interval pattern repeats from one control step to the next (and between
    runs), so condensing is paid once per pattern."""
    parts = [cop_position_axis(T / 1000.0, w) for T in T_ms]
    Ux, Uu = condense([p[0] for p in parts], [p[1] for p in parts])  # (3N, 3), (3N, N)
    Ox, Ou = condense_output([p[2] for p in parts], [np.array([[p[3]]]) for p in parts], Ux, Uu)
    out = _Condensed(Uu, Ou, _two_axes(Uu, 3, 1), _two_axes(Ux, 3, 3), _two_axes(Uu.sum(axis=1, keepdims=True), 3, 1),
                     _two_axes(Ou, 1, 1), _two_axes(Ox, 1, 3), _two_axes(Ou.sum(axis=1, keepdims=True), 1, 1))
    for a in vars(out).values():
        a.setflags(write=False)
    return out


@lru_cache(maxsize=64)
def _selections(N: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows of ``Ĉ`` holding the positions, velocities and accelerations of both axes."""
    k = 6 * np.arange(N)[:, None]
    return tuple(np.ravel(k + [i, 3 + i]) for i in range(3))


def form_step(preview: PreviewHorizon, cstate: np.ndarray, com_height: float,
              support_position: np.ndarray, g: float = G) -> WalkingStep:
    """Condense the model over ``preview`` from the CoM state ``cstate`` (6,) and the current
    support position ``p_0`` (world, m)."""
    N, M = len(preview.intervals), preview.M
    w = omega(com_height, g)
    C = _condensed(tuple(iv.T_ms for iv in preview.intervals), w)
    Ir = np.zeros((N, M))
    for j, k in enumerate(preview.variable_steps):
        Ir[k:, j] = 1.0
    Rh = _rotations([preview.interval_state(k).yaw for k in range(N)])
    Rh_d = block_diag(Rh)
    Rp_d = block_diag(_rotations(preview.step_frames())) if M else np.zeros((0, 0))
    p0 = np.asarray(support_position, dtype=float)
    c0 = np.asarray(cstate, dtype=float)
    S = np.hstack([C.Uu2 @ Rh_d, _two_axes(C.Uu @ Ir, 3, 1) @ Rp_d])  # (2.18)
    s = C.Uu1 @ p0 + C.Ux2 @ c0
    Sdz = np.hstack([C.Ou2 @ Rh_d, _two_axes(C.Ou @ Ir, 1, 1) @ Rp_d])  # (2.19)
    sdz = C.Ou1 @ p0 + C.Ox2 @ c0
    n = 2 * (N + M)
    V = _two_axes(Ir, 1, 1) @ Rp_d  # (2.5)
    L = _two_axes(np.tril(np.ones((M, M))), 1, 1)
    pos, vel, acc = _selections(N)
    eye = np.eye(n)
    Dcpv = two_axes(np.array([[0.0, 1.0, 1.0 / w]]))  # capture-point velocity ċ + c̈/ω
    last = slice(6 * (N - 1), 6 * N)
    expressions = {
        "com_state": Affine(S, s, "interval"),
        "com_position": Affine(S[pos], s[pos], "interval"),
        "com_velocity": Affine(S[vel], s[vel], "interval"),
        "com_acceleration": Affine(S[acc], s[acc], "interval"),
        "cop_local": Affine(eye[: 2 * N], np.zeros(2 * N), "interval"),
        "cop": Affine(np.hstack([Rh_d, V]), np.tile(p0, N), "interval"),  # (2.9)
        "cop_velocity": Affine(Sdz, sdz, "interval"),
        "footsteps_local": Affine(eye[2 * N:], np.zeros(2 * M), "step"),
        "footsteps": Affine(np.hstack([np.zeros((2 * M, 2 * N)), L @ Rp_d]), np.tile(p0, M), "step"),  # (2.3)
        "capture_point_velocity_end": Affine(Dcpv @ S[last], Dcpv @ s[last], "fixed"),
    }
    cop_b = [preview.interval_state(k).cop_bounds for k in range(N)]
    step_b = [preview.step_state(j).step_bounds for j in range(M)]
    st_lo = np.concatenate([b[0] for b in step_b]) if M else np.zeros(0)
    st_hi = np.concatenate([b[1] for b in step_b]) if M else np.zeros(0)
    # fixed footsteps (the original's Hierarchy01): x at the longest step, y at the inner bound
    fixed = np.array([[hi[0], lo[1] if abs(lo[1]) <= abs(hi[1]) else hi[1]] for lo, hi in step_b]).ravel() if M else np.zeros(0)
    return WalkingStep(
        N, M, expressions,
        references={"walk_velocity": np.concatenate([iv.velocity for iv in preview.intervals])},
        regions={"cop_support": (np.concatenate([b[0] for b in cop_b]), np.concatenate([b[1] for b in cop_b])),
                 "footstep_region": (st_lo, st_hi), "footstep_fixed": (fixed, fixed.copy())},
        Rh=Rh, omega=w)
