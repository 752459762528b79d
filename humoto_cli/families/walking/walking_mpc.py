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

from dataclasses import dataclass, field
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
    #: WPG v.04: ``(P, Q, x)`` of the world plan ``P chi + Q x`` (:attr:`_Shape.plan`, ``x = [p_0; ĉ_0]``)
    world: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    #: a step solved in other variables than the spec's records itself in the spec's
    #: (:meth:`.dcm.DcmStep.spec_record`); ``None``: the model records the step as it is
    spec_record = None

    @property
    def n(self) -> int:
        return sum(self.variables.values())

    def plan(self, chi: np.ndarray) -> dict[str, np.ndarray]:
        """The solution ``chi`` in the world frame, rows [x, y]: the CoP (``cop``) and the CoM
        (``com``, the expression ``com_position``) at each interval's end, the variable
        footsteps (``footsteps``).  WPG v.04 evaluates the three in one product
        (:attr:`world`), any other model its expressions one by one."""
        if self.world is None:
            e = self.expressions
            return {key: e[name].value(chi).reshape(-1, 2) for key, name in _PLAN.items()}
        P, Q, x = self.world
        v = (P @ chi + Q @ x).reshape(-1, 2)
        N, M = self.N, self.M
        return {"cop": v[:N], "footsteps": v[N:N + M], "com": v[N + M:]}


#: the parts of a step's plan (:meth:`WalkingStep.plan`): the expressions they are
_PLAN = {"cop": "cop", "footsteps": "footsteps", "com": "com_position"}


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


@dataclass(frozen=True)
class _Shape:
    """The matrices of one step's expressions over a horizon of one :attr:`PreviewHorizon.shape`
    (and ``ω``), read-only: the same objects at every step of that shape, so that the
    program compiles its hierarchy once for them (:mod:`humoto_cli.spec.structure`)."""

    N: int
    M: int
    matrices: dict[str, np.ndarray]  # expression -> M
    zeros: dict[str, np.ndarray]  # the offsets of the expressions that are variables (zero)
    #: the offsets that depend on the state: expression -> ``K`` with ``m = K [p_0; ĉ_0]``
    #: (``K = [U_u 1_N, U_x]`` of (2.18), its rows, ``[O_u 1_N, O_x]`` of (2.19), ...)
    offsets: dict[str, np.ndarray]
    #: the world plan stacked (:meth:`WalkingStep.plan`): ``(P, Q)``, the rows of ``cop``,
    #: ``footsteps`` and ``com_position`` in ``P chi + Q [p_0; ĉ_0]`` (their offsets
    #: ``1_N ⊗ p_0``, ``1_M ⊗ p_0`` and ``K`` of the positions as ``Q``'s rows)
    plan: tuple[np.ndarray, np.ndarray]
    #: the expressions that do not depend on the state (:func:`_local`), made when first asked for
    constants: dict = field(default_factory=dict, compare=False, repr=False)


@lru_cache(maxsize=256)
def _shape(shape: tuple, w: float) -> _Shape:
    """The matrices of (2.18), (2.9), (2.19), (2.3) for a horizon ``shape`` (cached: a walk's
    shapes repeat from one footstep to the next, and between runs)."""
    T_ms, variable_steps, yaws, frames = shape
    N, M = len(T_ms), len(variable_steps)
    C = _condensed(T_ms, w)
    Ir, Rh_d, Rp_d = _geometry(N, variable_steps, yaws, frames)
    n = 2 * (N + M)
    state = np.hstack([C.Uu2 @ Rh_d, _two_axes(C.Uu @ Ir, 3, 1) @ Rp_d])
    pos, vel, acc = _selections(N)
    D = two_axes(np.array([[0.0, 1.0, 1.0 / w]]))
    matrices = {
        "com_state": state, "com_position": state[pos], "com_velocity": state[vel], "com_acceleration": state[acc],
        "cop_local": np.eye(2 * N, n),
        "cop": np.hstack([Rh_d, _two_axes(Ir, 1, 1) @ Rp_d]),
        "cop_velocity": np.hstack([C.Ou2 @ Rh_d, _two_axes(C.Ou @ Ir, 1, 1) @ Rp_d]),
        "footsteps_local": np.eye(2 * M, n, 2 * N),
        "footsteps": footsteps_world(frames, np.zeros(2), 2 * N, n).M,
        "capture_point_velocity_end": D @ state[6 * (N - 1):6 * N],
    }
    zeros = {"cop_local": np.zeros(2 * N), "footsteps_local": np.zeros(2 * M)}
    K = np.hstack([C.Uu1, C.Ux2])
    offsets = {"com_state": K, "com_position": K[pos], "com_velocity": K[vel], "com_acceleration": K[acc],
               "cop_velocity": np.hstack([C.Ou1, C.Ox2]), "capture_point_velocity_end": D @ K[6 * (N - 1):6 * N]}
    repeat = np.zeros((2 * (N + M), 8))  # 1_{N+M} ⊗ p_0 = repeat [p_0; ĉ_0]
    repeat[:, :2] = np.tile(_I2, (N + M, 1))
    plan = (np.vstack([matrices["cop"], matrices["footsteps"], matrices["com_position"]]),
            np.vstack([repeat, offsets["com_position"]]))
    for a in (*matrices.values(), *zeros.values(), *offsets.values(), *plan):
        a.setflags(write=False)
    return _Shape(N, M, matrices, zeros, offsets, plan)


def _of_state(name: str, layout: Layout):
    """The factory of an expression whose offset is linear in the state: ``K [p_0; ĉ_0]``."""
    def made(e: Expressions) -> Affine:
        S, x0, _ = e.context
        return Affine(S.matrices[name], S.offsets[name] @ x0, layout)
    return made


def _cop(e: Expressions) -> Affine:  # (2.9), V = (I_R ⊗ I) diag(R_{p_j}) (2.5)
    S, _, p0 = e.context
    return Affine(S.matrices["cop"], _repeat(p0, S.N), XY_INTERVALS)


def _footsteps(e: Expressions) -> Affine:  # (2.3)
    S, _, p0 = e.context
    return Affine(S.matrices["footsteps"], _repeat(p0, S.M), XY_STEPS)


def _repeat(p: np.ndarray, k: int) -> np.ndarray:
    """``1_k ⊗ p``: ``k`` copies of the pair ``p`` (``np.tile`` costs more than the copy)."""
    out = np.empty((k, 2))
    out[:] = p
    return out.reshape(-1)


def _local(name: str, layout: Layout):
    """The factory of an expression that is variables themselves (zero offset): the same
    (immutable) :class:`Affine` for every step of a shape, kept with the shape."""
    def made(e: Expressions) -> Affine:
        S = e.context[0]
        a = S.constants.get(name)
        if a is None:
            a = S.constants[name] = Affine(S.matrices[name], S.zeros[name], layout)
        return a
    return made


_FACTORIES = {
    "com_state": _of_state("com_state", COM_STATE),  # (2.18)
    "com_position": _of_state("com_position", XY_INTERVALS), "com_velocity": _of_state("com_velocity", XY_INTERVALS),
    "com_acceleration": _of_state("com_acceleration", XY_INTERVALS), "cop_local": _local("cop_local", XY_INTERVALS),
    "cop": _cop, "cop_velocity": _of_state("cop_velocity", XY_INTERVALS),  # (2.19)
    "footsteps_local": _local("footsteps_local", XY_STEPS), "footsteps": _footsteps,
    "capture_point_velocity_end": _of_state("capture_point_velocity_end", XY),  # ċ + c̈/ω at the horizon's end
}


def form_step(preview: PreviewHorizon, cstate: np.ndarray, com_height: float,
              support_position: np.ndarray, g: float = G) -> WalkingStep:
    """Condense the model over ``preview`` from the CoM state ``cstate`` (6,) and the current
    support position ``p_0`` (world, m)."""
    w = omega(com_height, g)
    S = preview.derive(("cop_position", w), lambda: _shape(preview.shape, w))
    x0 = np.concatenate((support_position, cstate))  # [p_0; ĉ_0]
    references, regions = walk_bounds_and_references(preview)
    return WalkingStep(S.N, S.M, Expressions(_FACTORIES, (S, x0, x0[:2])), references, regions, w,
                       {"cop": 2 * S.N, "footsteps": 2 * S.M}, {"cop": XY_INTERVALS, "footsteps": XY_STEPS}, preview, (*S.plan, x0))


def _geometry(N: int, variable_steps, yaws, frames) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``I_R`` (2.6), ``diag_k R(θ_k)`` of the interval supports and ``diag_j R(θ_{p_j})`` of
    the footstep frames, for ``N`` intervals, the footsteps made at the intervals
    ``variable_steps``, the yaws of the intervals' supports and of the footsteps' frames."""
    M = len(variable_steps)
    Ir = np.zeros((N, M))
    for j, k in enumerate(variable_steps):
        Ir[k:, j] = 1.0
    return Ir, _rotation_blocks(tuple(yaws)), _rotation_blocks(tuple(frames))


@lru_cache(maxsize=256)
def _rotation_blocks(yaws: tuple[float, ...]) -> np.ndarray:
    """``diag_k R(θ_k)`` (read-only; cached: the horizons of a walk share their yaws far more
    often than their shapes)."""
    out = block_diag(rotations(yaws)) if yaws else np.zeros((0, 0))
    out.setflags(write=False)
    return out


@lru_cache(maxsize=256)
def _footstep_block(frames: tuple[float, ...]) -> np.ndarray:
    """``(L ⊗ I) diag(R_{p_j})`` of (2.3) for the footsteps' frames (read-only, cached)."""
    out = _two_axes(np.tril(np.ones((len(frames), len(frames)))), 1, 1) @ _rotation_blocks(frames)
    out.setflags(write=False)
    return out


def footsteps_world(frames, p0: np.ndarray, start: int, n: int) -> Affine:
    """The variable footsteps in the world (2.3), the footstep variables at column ``start``
    of an ``n``-vector, the yaws of their ``frames``: ``(L ⊗ I) diag(R_{p_j}) P + 1_M ⊗ p_0``."""
    M = len(frames)
    Mx = np.zeros((2 * M, n))
    Mx[:, start:start + 2 * M] = _footstep_block(tuple(frames))
    return Affine(Mx, np.tile(p0, M), XY_STEPS)


def walk_bounds_and_references(preview: PreviewHorizon) -> tuple[dict, dict]:
    """The CoM velocity reference of each interval (world) and the regions of the CoP (in
    each support frame) and of the footsteps (each in the preceding footstep's frame), of
    :attr:`PreviewHorizon.bounds` (read-only arrays, in fresh dicts)."""
    b = preview.bounds
    return ({"walk_velocity": b["walk_velocity"]},
            {"cop_support": (b["cop_lower"], b["cop_upper"]), "footstep_region": (b["step_lower"], b["step_upper"]),
             "footstep_fixed": (b["step_fixed"], b["step_fixed"])})
