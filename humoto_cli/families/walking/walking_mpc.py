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
j)``, ``I_R`` the 0/1 matrix of (2.6), ``L`` lower triangular ones.  Manual typos: (2.2) sums
``R_{p_{i-1}} p_j`` (the summand is footstep ``i``: ``R_{p_{i-1}} p_i``); (2.27) and (2.29) write
``U_x`` for ``O_x`` (the CoP velocity depends on ``ĉ_0`` through ``O_x``); (2.4) labels its
selection matrix ``I_fps`` twice; (2.5) names ``I_R ⊗ I`` as ``I_p ⊗ I``; (2.46) gives the CoP
term three blocks for the two of ``X = [Z; P]`` (it is ``diag(I, 0)``).  The weights of (2.39)
``α/2, β/2, γ/2`` are the original's gains ``g`` with ``α = 2 g²`` (gain 0.7071 ≙ α = 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .preview_horizon import PreviewHorizon
from ...mpc.condensing import condense, condense_output
from ...mpc.kronecker import block_diag, block_kron
from ...mpc.affine import INTERVAL, XY, XY_INTERVALS, XY_STEPS, Affine, Expressions, Layout
from ...mpc.frames import rotations
from .point_mass import G, cop_position_axis, omega, two_axes

Bounds2 = tuple[np.ndarray, np.ndarray]
_I2 = np.eye(2)
#: the CoM state of each interval's end, [x ẋ ẍ y ẏ ÿ] (1.3)
COM_STATE = Layout(INTERVAL, 6, ("x", "vx", "ax", "y", "vy", "ay"))


def _two_axes(U: np.ndarray, p: int, q: int) -> np.ndarray:
    """``I_2 ⊠ U`` (3.28) for ``U`` made of ``p x q`` blocks: both axes of a one-axis matrix."""
    return block_kron(_I2, U, (p, q))


@dataclass
class WalkingStep:
    """Everything one control step's tasks are built from."""

    N: int
    M: int
    expressions: Expressions
    references: dict[str, np.ndarray]  # name -> per-row values
    regions: dict[str, Bounds2]  # name -> (lower, upper) per row
    omega: float
    variables: dict[str, int]  # name -> size, in the order of chi
    layouts: dict  # name -> Layout of each variable block (how it shifts by one control period)
    preview: PreviewHorizon | None = None  # the horizon the step was condensed over

    @property
    def n(self) -> int:
        return sum(self.variables.values())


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
    Ir, Rh_d, Rp_d = support_geometry(preview)

    p0 = np.asarray(support_position, dtype=float)
    c0 = np.asarray(cstate, dtype=float)
    n = 2 * (N + M)
    pos, vel, acc = _selections(N)
    last = slice(6 * (N - 1), 6 * N)

    def state():  # (2.18)
        return Affine(np.hstack([C.Uu2 @ Rh_d, _two_axes(C.Uu @ Ir, 3, 1) @ Rp_d]), C.Uu1 @ p0 + C.Ux2 @ c0, COM_STATE)

    def rows(sel):
        return lambda e: e["com_state"].rows(sel, XY_INTERVALS)

    def cop():  # (2.9), V = (I_R ⊗ I) diag(R_{p_j}) (2.5)
        return Affine(np.hstack([Rh_d, _two_axes(Ir, 1, 1) @ Rp_d]), np.tile(p0, N), XY_INTERVALS)

    def cop_velocity():  # (2.19)
        return Affine(np.hstack([C.Ou2 @ Rh_d, _two_axes(C.Ou @ Ir, 1, 1) @ Rp_d]), C.Ou1 @ p0 + C.Ox2 @ c0, XY_INTERVALS)

    def footsteps():  # (2.3)
        return footsteps_world(Rp_d, p0, 2 * N, n)

    def capture_point_velocity(e):  # ċ + c̈/ω at the horizon's end
        D = two_axes(np.array([[0.0, 1.0, 1.0 / w]]))
        return Affine(D @ e["com_state"].M[last], D @ e["com_state"].m[last], XY)

    expressions = Expressions({
        "com_state": lambda e: state(),
        "com_position": rows(pos), "com_velocity": rows(vel), "com_acceleration": rows(acc),
        "cop_local": lambda e: Affine(np.eye(2 * N, n), np.zeros(2 * N), XY_INTERVALS),
        "cop": lambda e: cop(),
        "cop_velocity": lambda e: cop_velocity(),
        "footsteps_local": lambda e: Affine(np.eye(2 * M, n, 2 * N), np.zeros(2 * M), XY_STEPS),
        "footsteps": lambda e: footsteps(),
        "capture_point_velocity_end": capture_point_velocity,
    })
    references, regions = walk_bounds_and_references(preview)
    return WalkingStep(N, M, expressions, references, regions, w, {"cop": 2 * N, "footsteps": 2 * M},
                       {"cop": XY_INTERVALS, "footsteps": XY_STEPS}, preview)


def support_geometry(preview: PreviewHorizon) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``I_R`` (2.6), ``diag_k R(θ_k)`` of the interval supports and ``diag_j R(θ_{p_j})`` of
    the footstep frames."""
    N, M = len(preview.intervals), preview.M
    Ir = np.zeros((N, M))
    for j, k in enumerate(preview.variable_steps):
        Ir[k:, j] = 1.0
    Rh_d = block_diag(rotations([preview.interval_state(k).yaw for k in range(N)]))
    Rp_d = block_diag(rotations(preview.step_frames())) if M else np.zeros((0, 0))
    return Ir, Rh_d, Rp_d


def footsteps_world(Rp_d: np.ndarray, p0: np.ndarray, start: int, n: int) -> Affine:
    """The variable footsteps in the world (2.3), the footstep variables at column ``start``
    of an ``n``-vector: ``(L ⊗ I) diag(R_{p_j}) P + 1_M ⊗ p_0``."""
    M = Rp_d.shape[0] // 2
    Mx = np.zeros((2 * M, n))
    Mx[:, start:start + 2 * M] = _two_axes(np.tril(np.ones((M, M))), 1, 1) @ Rp_d
    return Affine(Mx, np.tile(p0, M), XY_STEPS)


def walk_bounds_and_references(preview: PreviewHorizon) -> tuple[dict, dict]:
    """The CoM velocity reference of each interval (world) and the regions of the CoP (in
    each support frame) and of the footsteps (each in the preceding footstep's frame)."""
    N, M = len(preview.intervals), preview.M
    cop_b = [preview.interval_state(k).cop_bounds for k in range(N)]
    step_b = [preview.step_state(j).step_bounds for j in range(M)]
    st_lo = np.concatenate([b[0] for b in step_b]) if M else np.zeros(0)
    st_hi = np.concatenate([b[1] for b in step_b]) if M else np.zeros(0)
    # fixed footsteps (the original's Hierarchy01): x at the longest step, y at the inner bound
    fixed = np.array([[hi[0], lo[1] if abs(lo[1]) <= abs(hi[1]) else hi[1]] for lo, hi in step_b]).ravel() if M else np.zeros(0)
    return ({"walk_velocity": np.concatenate([iv.velocity for iv in preview.intervals])},
            {"cop_support": (np.concatenate([b[0] for b in cop_b]), np.concatenate([b[1] for b in cop_b])),
             "footstep_region": (st_lo, st_hi), "footstep_fixed": (fixed, fixed.copy())})
