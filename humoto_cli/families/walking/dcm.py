"""WPG v.04 solved in a well-conditioned parametrisation for long horizons: the divergent
component of motion (DCM) instead of the CoP as the solver's variables.

Why.  With the CoP as control the point mass has the unstable mode ``e^{ω t}``
(``ω = sqrt(g / c^z)`` ≈ 3.47/s for HRP-2): the condensed rows of the CoM (2.18) hold
``e^{ω (t_k - t_j)}``, and ``H = Σ g² Mᵀ M`` of the objective level spans about
``e^{2 ω N T}`` (N = 64, T = 0.1 s: ~1e19), beyond double precision: the level's answer carries
no certificate.  Only a change of the variables removes that (scaling the objective's rows
would change the weights, i.e. the problem); this one is affine and bijective, so the optimum
is the same point, mapped back to the CoP after the solve (the spec's variables, the log and
every expression of the record stay those of :mod:`.walking_mpc`).

The model (manual Part II 1.17-1.27, per axis).  Within interval ``k`` (length ``T_k``) the CoP
moves linearly from ``z_k`` to ``z_{k+1}`` (1.18-1.19: constant CoP velocity), and
``c̈ = ω² (c - z)``.  With ``ξ = c + ċ/ω`` (the DCM, ``ξ' = ω (ξ - z)``) and ``η = c - ċ/ω``
(``η' = -ω (η - z)``), integrating a linear CoP over the interval gives (``e_k = e^{ω T_k}``,
``a_k = (e_k - 1) / (ω T_k)``; ``η`` with ``ω -> -ω``: ``f_k = e^{-ω T_k}``,
``a'_k = (1 - f_k) / (ω T_k)``)::

    ξ_{k+1} = e_k ξ_k - (e_k - a_k) z_k - (a_k - 1) z_{k+1}
    η_{k+1} = f_k η_k - (f_k - a'_k) z_k - (a'_k - 1) z_{k+1}

(the manual derives no DCM; this follows from ``c̈ = ω² (c - z)``, i.e. (1.11) with
(1.13), and the linear CoP of (1.18)-(1.19); it is checked against the matrices of
:func:`.point_mass.cop_position_axis`, which follow the Maxima listing 1.2 where the printed
(1.25)-(1.26) have typos, to rounding in the tests).  The relation
``z_k = (e ξ_k - ξ_{k+1}) / (e - 1)`` holds for a CoP held *constant* over each interval; it
is not this model's: here ``ξ_{k+1}`` depends on two CoPs, and with ``ξ`` as the variables the
CoP follows from ``z_{k+1} = (e ξ_k - ξ_{k+1} - (e - a) z_k) / (a - 1)``, a recursion with
factor ``-(e - a) / (a - 1) ≈ -(1 + ω T / 3)``: the CoP rows would again grow exponentially,
``e^{ω N T / 3}``.  The variables here are instead ::

    d_k = (e_k ξ_k - (e_k - a_k) z_k) / a_k         (k = 0 .. N; d_0 known from ĉ_0)

which by the first relation is also ``(ξ_{k+1} + (a_k - 1) z_{k+1}) / a_k``, a weighted mean of
the DCM and the CoP at the interval's end (at rest, ``c = z``, ``d = c``: a position).  For
``d_N`` the interval after the horizon is taken to be as long as its last one.  Eliminating
``ξ`` gives the CoP of every interval end from two neighbouring variables (bidiagonal)::

    z_{k+1} = (e_{k+1} a_k d_k - a_{k+1} d_{k+1}) / (e_{k+1} a_k - a_{k+1})   (k = 0 .. N-1)
    ξ_{k+1} = a_k d_k - (a_k - 1) z_{k+1}

and ``η`` follows the CoP stably (``f_k < 1``).  So ``c = (ξ + η) / 2``, ``ċ = ω (ξ - η) / 2``,
``c̈ = ω² (c - z)`` and ``ż_k = (z_{k+1} - z_k) / T_k`` have bounded coefficients in ``d``
(the CoP's are ``e / (e - 1)`` ≈ 3.4 and ``1 / (e - 1)`` ≈ 2.4 at ``T`` = 0.1 s), and the
objective's Hessian stays well conditioned at any ``N`` (``ċ`` ≈ ``ω d / 2`` when the CoP is
still: every direction of ``d`` costs).  The price: the CoP of each interval in its support
frame, ``Z_k = R_kᵀ (z_k - p̂_k)`` (2.7), is no longer a variable but a general row of
``d_{k-1}, d_k`` and the footsteps before it, so the CoP bounds are general inequality rows
(footsteps stay simple bounds).  Decision vector of the solver: ``[D; P]``, ``D`` the ``d_k``
(world, [x, y] per interval end, shifted by one interval by a hot start like the CoP), ``P``
the footsteps as in (2.18).

``model.parametrisation`` chooses: ``cop`` (the manual's (2.18)), ``dcm`` (this module), or
``auto`` (the default): ``dcm`` when the horizon is so long that the CoP parametrisation's
weights would span more than :data:`AUTO_SPAN` (``e^{2 ω N T}``, see :func:`parametrisation`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ...core.hierarchy import Solution
from ...mpc.affine import INTERVAL_HOLD, XY, XY_INTERVALS, XY_STEPS, Affine, Expressions, Layout
from ...mpc.frames import rotations
from .model import StepRecord, WalkingModel
from .point_mass import G, omega, two_axes
from .preview_horizon import PreviewHorizon
from .walking_mpc import (COM_STATE, WalkingStep, _Shape, _footsteps, _geometry, _local, _of_state, _selections,
                          _two_axes, footsteps_world, form_step, walk_bounds_and_references)

_I2 = np.eye(2)
#: the variables d_k, [x, y] per interval end; a hot start holds the last one for the interval
#: that enters (zero would put the CoP of the last interval far outside its support)
DCM_LAYOUT = Layout(INTERVAL_HOLD, 2, ("x", "y"))

#: ``auto`` picks ``dcm`` when ``e^{2 ω N T}`` (how far the CoP parametrisation's weights
#: spread, the horizon's unstable growth squared) exceeds this: 1e8, four orders of magnitude
#: below the 1e12 beyond which the solvers warn, so that every shipped scenario (N = 16, T =
#: 0.1 s: e^{11} = 7e4) keeps the manual's formulation and its regression references, and
#: N >= 27 at T = 0.1 s on HRP-2 solves in the DCM
AUTO_SPAN = 1e8


def parametrisation(choice: str, N: int, T: float, w: float) -> str:
    """``cop`` or ``dcm`` for the spec's ``model.parametrisation`` (``auto``: by the horizon's
    unstable growth ``e^{ω N T}``, see :data:`AUTO_SPAN`)."""
    if choice != "auto":
        return choice
    return "dcm" if 2.0 * w * N * T > math.log(AUTO_SPAN) else "cop"


@dataclass(frozen=True)
class DcmAxis:
    """One axis of the DCM parametrisation over one pattern of interval lengths: every
    quantity is ``U_d d + U_0 ĉ_0`` with ``d = (d_1 .. d_N)`` and ``ĉ_0 = (c, ċ, c̈)`` now."""

    state_d: np.ndarray  # (3N, N): [c, ċ, c̈] at each interval's end
    state_0: np.ndarray  # (3N, 3)
    cop_d: np.ndarray  # (N, N): z_1 .. z_N, bidiagonal
    cop_0: np.ndarray  # (N, 3)
    dz_d: np.ndarray  # (N, N): ż_0 .. ż_{N-1}
    dz_0: np.ndarray  # (N, 3)
    d0: np.ndarray  # (3,): d_0 = d0 @ ĉ_0
    e: np.ndarray  # (N + 1,) e^{ω T_k}, the last one for the interval after the horizon
    a: np.ndarray  # (N + 1,) (e_k - 1) / (ω T_k)


@lru_cache(maxsize=64)
def dcm_axis(T_ms: tuple[int, ...], w: float) -> DcmAxis:
    """The matrices of :class:`DcmAxis` (cached per pattern, as :func:`.walking_mpc._condensed`)."""
    N = len(T_ms)
    T = np.array(T_ms + T_ms[-1:], dtype=float) / 1000.0  # T_N: the interval after the horizon
    x = w * T
    e, f = np.exp(x), np.exp(-x)
    a, ap = np.expm1(x) / x, -np.expm1(-x) / x
    # every quantity as a row over [d_1 .. d_N, c_0, ċ_0, c̈_0]
    n = N + 3
    xi = np.zeros(n)
    xi[N:] = [1.0, 1.0 / w, 0.0]
    eta = np.zeros(n)
    eta[N:] = [1.0, -1.0 / w, 0.0]
    z = np.zeros(n)
    z[N:] = [1.0, 0.0, -1.0 / w**2]
    d = (e[0] * xi - (e[0] - a[0]) * z) / a[0]
    d0 = d[N:].copy()
    state, cop, dz = np.zeros((N, 3, n)), np.zeros((N, n)), np.zeros((N, n))
    for k in range(N):
        d_next = np.zeros(n)
        d_next[k] = 1.0
        z_next = (e[k + 1] * a[k] * d - a[k + 1] * d_next) / (e[k + 1] * a[k] - a[k + 1])
        xi_next = a[k] * d - (a[k] - 1.0) * z_next
        eta = f[k] * eta - (f[k] - ap[k]) * z - (ap[k] - 1.0) * z_next
        c = (xi_next + eta) / 2
        state[k] = [c, w * (xi_next - eta) / 2, w**2 * (c - z_next)]
        dz[k] = (z_next - z) / T[k]
        cop[k] = z_next
        z, d = z_next, d_next
    state = state.reshape(3 * N, n)
    out = DcmAxis(state[:, :N], state[:, N:], cop[:, :N], cop[:, N:], dz[:, :N], dz[:, N:], d0, e, a)
    for v in vars(out).values():
        v.setflags(write=False)
    return out


@dataclass(frozen=True)
class _World:
    """Both axes of :class:`DcmAxis`, padded to the ``2M`` footstep columns of one step (the
    world-frame quantities do not depend on the footsteps)."""

    state: np.ndarray  # (6N, n)
    state_0: np.ndarray  # (6N, 6)
    cop: np.ndarray  # (2N, n)
    cop_0: np.ndarray  # (2N, 6)
    dz: np.ndarray
    dz_0: np.ndarray
    rows: tuple[np.ndarray, np.ndarray, np.ndarray]  # the rows of state: positions, velocities, accelerations


@lru_cache(maxsize=32)  # ~1 MB each at N = 64: a bounded cache (patterns x footstep counts)
def _world(T_ms: tuple[int, ...], w: float, M: int) -> _World:
    ax = dcm_axis(T_ms, w)
    pad = lambda U: np.hstack([U, np.zeros((U.shape[0], 2 * M))])  # noqa: E731
    state = pad(_two_axes(ax.state_d, 3, 1))
    out = _World(state, _two_axes(ax.state_0, 3, 3), pad(_two_axes(ax.cop_d, 1, 1)), _two_axes(ax.cop_0, 1, 3),
                 pad(_two_axes(ax.dz_d, 1, 1)), _two_axes(ax.dz_0, 1, 3), tuple(state[s] for s in _selections(len(T_ms))))
    for v in (out.state, out.state_0, out.cop, out.cop_0, out.dz, out.dz_0, *out.rows):
        v.setflags(write=False)
    return out


@lru_cache(maxsize=256)  # beyond _world's matrices (shared), ~0.2 MB each at N = 64
def _shape(shape: tuple, w: float) -> _Shape:
    """The matrices of every expression of :func:`form_dcm_step` over a horizon ``shape``
    (:attr:`PreviewHorizon.shape`) and ``ω``, read-only and cached as
    :func:`.walking_mpc._shape`: the same objects at every step of that shape, so that the
    program keeps its compiled hierarchy (and a solver what it made of the levels' rows),
    and a step computes only its offsets ``K [p_0; ĉ_0]``.  In ``[D; P]``:

    * world frame (:class:`_World`): ``Ĉ``, its positions, velocities, accelerations, the
      CoP ``z`` and ``ż``; their offsets ``U_0 ĉ_0`` (no ``p_0``, no footsteps: ``d`` is in
      the world);
    * the CoP in its support frames (2.7), ``Z = R_hᵀ (z - V P - 1_N ⊗ p_0)`` with
      ``V = (I_R ⊗ I) diag(R_{p_j})`` (2.5), (2.9);
    * the footsteps (2.3), local (the variables) and in the world;
    * ``ċ + c̈/ω`` at the horizon's end;

    and, as ``plan``, what :meth:`DcmStep.plan` evaluates the world plan's CoP and footsteps
    from: one axis's ``z = U_d d + U_0 ĉ_0`` (:class:`DcmAxis`, ``d`` of that axis; the two
    axes as the two columns of ``D``): ``U_d``, the three columns of ``U_0``, the footsteps'
    block ``(L ⊗ I) diag(R_{p_j})`` of (2.3), and the numbers of the first row ``z_1``:
    ``U_d[0, 0]`` (its only entry: ``U_d`` is bidiagonal and ``d_0`` is a function of
    ``ĉ_0``) and ``U_0[0]``."""
    T_ms, variable_steps, yaws, frames = shape
    N, M = len(T_ms), len(variable_steps)
    W = _world(T_ms, w, M)
    Ir, _, Rp_d = _geometry(N, variable_steps, yaws, frames)
    R = rotations(yaws)  # (N, 2, 2): R_h block by block

    def local(rows: np.ndarray) -> np.ndarray:  # R_hᵀ rows: R_kᵀ applied to each [x, y] pair of rows
        return np.einsum("kji,kjn->kin", R, rows.reshape(N, 2, -1)).reshape(rows.shape)

    n = 2 * (N + M)
    cop_local = W.cop.copy()
    if M:
        cop_local[:, 2 * N:] = -_two_axes(Ir, 1, 1) @ Rp_d
    last = slice(6 * (N - 1), 6 * N)
    D = two_axes(np.array([[0.0, 1.0, 1.0 / w]]))
    matrices = {
        "com_state": W.state, "com_position": W.rows[0], "com_velocity": W.rows[1], "com_acceleration": W.rows[2],
        "cop_local": local(cop_local), "cop": W.cop, "cop_velocity": W.dz,
        "footsteps_local": np.eye(2 * M, n, 2 * N),
        "footsteps": footsteps_world(frames, np.zeros(2), 2 * N, n).M,
        "capture_point_velocity_end": D @ W.state[last],
    }
    zeros = {"footsteps_local": np.zeros(2 * M)}
    world = lambda U: np.hstack([np.zeros((U.shape[0], 2)), U])  # noqa: E731  (K of [p_0; ĉ_0]: no p_0)
    K = world(W.state_0)
    pos, vel, acc = _selections(N)
    offsets = {"com_state": K, "com_position": K[pos], "com_velocity": K[vel], "com_acceleration": K[acc],
               "cop_local": local(np.hstack([-np.tile(_I2, (N, 1)), W.cop_0])), "cop": world(W.cop_0),
               "cop_velocity": world(W.dz_0), "capture_point_velocity_end": D @ K[last]}
    ax = dcm_axis(T_ms, w)
    columns = tuple(ax.cop_0[:, j:j + 1].copy() for j in range(3))  # U_0's, each (N, 1)
    # z_1 is a function of d_1 and ĉ_0 alone (U_d is bidiagonal, d_0 a function of ĉ_0)
    first = (float(ax.cop_d[0, 0]), *ax.cop_0[0].tolist())
    plan = (ax.cop_d, columns, matrices["footsteps"][:, 2 * N:], first)  # (DcmStep.plan)
    for a in (*matrices.values(), *zeros.values(), *offsets.values(), plan[0], *columns, plan[2]):
        a.setflags(write=False)
    return _Shape(N, M, matrices, zeros, offsets, plan)


_FACTORIES = {
    "com_state": _of_state("com_state", COM_STATE),
    "com_position": _of_state("com_position", XY_INTERVALS), "com_velocity": _of_state("com_velocity", XY_INTERVALS),
    "com_acceleration": _of_state("com_acceleration", XY_INTERVALS),
    "cop_local": _of_state("cop_local", XY_INTERVALS), "cop": _of_state("cop", XY_INTERVALS),
    "cop_velocity": _of_state("cop_velocity", XY_INTERVALS),
    "footsteps_local": _local("footsteps_local", XY_STEPS), "footsteps": _footsteps,
    "capture_point_velocity_end": _of_state("capture_point_velocity_end", XY),
}
#: the public step's expressions (:meth:`DcmStep.public`): each that of the step formed in the
#: spec's variables, which the mapping's ``context`` forms when first called
_PUBLIC_FACTORIES = {name: (lambda e, name=name: e.context()[name]) for name in _FACTORIES}


@dataclass
class DcmStep(WalkingStep):
    """A control step in the DCM parametrisation: ``variables`` ``{"dcm": 2N, "footsteps":
    2M}`` and every expression of :mod:`.walking_mpc` (same names, same rows) in them.
    :meth:`public` is the step of the manual's ``[Z; P]`` and :meth:`public_solution` a
    solution mapped there."""

    cop_map: Affine | None = None  # Z (support frames) as a function of [D; P]
    chi0: np.ndarray | None = None  # ĉ_0
    #: what :func:`.walking_mpc.form_step` forms the public step from besides the preview and
    #: the state: the CoM height (m) and gravity (m/s²)
    height_gravity: tuple[float, float] | None = None
    _public: WalkingStep | None = None  # public(), once made
    #: what :meth:`plan` is evaluated from: (U_d, U_0, the footsteps' block) of :func:`_shape`, p_0
    plan_parts: tuple | None = None

    def plan(self, chi: np.ndarray) -> Mapping[str, np.ndarray]:
        """The world plan of :meth:`.walking_mpc.WalkingStep.plan` from ``chi = [D; P]``,
        each part computed when first read (:class:`Plan`): the CoP ``z = U_d D + U_0 Ĉ_0ᵀ``
        (one axis's matrices, ``D`` the ``d_k`` as rows [x, y], ``Ĉ_0`` the state's axes as
        rows), the footsteps ``(L ⊗ I) diag(R_{p_j}) P + 1_M ⊗ p_0``, the CoM positions the
        expression ``com_position``."""
        return Plan(self, chi)

    def to_cop(self, y: np.ndarray) -> np.ndarray:
        """``[Z; P]`` (the spec's variables: the CoP in its support frames, the footsteps) of
        ``[D; P]``."""
        return np.concatenate([self.cop_map.value(y), y[2 * self.N:]])

    def from_cop(self, chi: np.ndarray) -> np.ndarray:
        """``[D; P]`` of ``[Z; P]``: the inverse of :meth:`to_cop`.  It integrates the
        unstable mode (``d_{k+1}`` from ``d_k`` with the factor ``e^{ω T}``), so rounding grows
        like ``e^{ω t}`` along the horizon: for tests and tools, not for the solve."""
        N = self.N
        z = self.public().expressions["cop"].value(chi).reshape(N, 2)
        ax = dcm_axis(tuple(iv.T_ms for iv in self.preview.intervals), self.omega)
        e, a = ax.e, ax.a
        c0 = self.chi0.reshape(2, 3)
        d = c0 @ ax.d0
        out = np.empty((N, 2))
        for k in range(N):
            d = (e[k + 1] * a[k] * d - (e[k + 1] * a[k] - a[k + 1]) * z[k]) / a[k + 1]
            out[k] = d
        return np.concatenate([out.ravel(), chi[2 * N:]])

    def public(self) -> WalkingStep:
        """This step in the spec's variables ``[Z; P]`` (the expressions of
        :func:`.walking_mpc.form_step`, formed when first asked for), made when first asked
        for."""
        made = self._public
        if made is None:
            N, M, preview = self.N, self.M, self.preview
            height, g = self.height_gravity
            lazy = Expressions(_PUBLIC_FACTORIES, _SpecForm((preview, self.chi0, height, self.plan_parts[1], g)))
            made = self._public = WalkingStep(N, M, lazy, self.references, self.regions, self.omega,
                                              {"cop": 2 * N, "footsteps": 2 * M}, {"cop": XY_INTERVALS, "footsteps": XY_STEPS},
                                              preview)
        return made

    def public_solution(self, solution: Solution) -> Solution:
        """``solution`` (of this step's hierarchy) in the spec's variables: the same
        objectives, violations and active set (the rows are the same: read from ``solution``
        when first asked for, :class:`SpecSolution`), ``chi = [Z; P]`` (:meth:`to_cop`, when
        first read: the loop reads the solver's own)."""
        out = SpecSolution(None, solution.status, None, None, None,
                           method=solution.method, backend=solution.backend, time_s=solution.time_s,
                           backend_time_s=solution.backend_time_s, iterations=solution.iterations,
                           message=solution.message, uncertified_reason=solution.uncertified_reason,
                           widening=solution.widening, warnings=solution.warnings)
        out.solved, out.step = solution, self
        return out

    def spec_record(self, model: WalkingModel, solution: Solution) -> StepRecord:
        """``model``'s record of this step solved (:meth:`WalkingModel.record` asks the step):
        a :class:`DcmRecord`, its step and solution in the spec's variables, the plan (world)
        from the solver's variables, and ``solved``: the solver's ``(DcmStep, Solution)``."""
        record = model.new_record(DcmRecord, self.preview, None, None)
        record._plan = self.plan(solution.chi)
        record.solved = (self, solution)
        return record


def _made_when_read(name: str, make: Callable[[StepRecord], object]) -> property:
    """A field of a record made by ``make(record)`` when read while it is ``None`` (then kept),
    set as a plain field."""

    def get(self):
        made = self.__dict__[name]
        if made is None:
            made = self.__dict__[name] = make(self)
        return made

    def put(self, value) -> None:
        self.__dict__[name] = value

    return property(get, put)


class DcmRecord(StepRecord):
    """The record of a step solved in the DCM (:meth:`DcmStep.spec_record`): ``program_step``
    (:meth:`DcmStep.public`) and ``solution`` (:meth:`DcmStep.public_solution`) are in the
    spec's variables, each made from ``solved`` when first read (then kept).  The loop's
    advance and monitor read neither (they read the solver's step, whose preview and
    references are the public step's objects); a run without a log never makes
    ``program_step``, but :func:`humoto_cli.sim.run.simulate`'s summary reads every step's
    ``solution`` (its times and warnings: a :class:`SpecSolution` of copied fields, ~1.4 µs)."""

    program_step = _made_when_read("program_step", lambda r: r.solved[0].public())
    solution = _made_when_read("solution", lambda r: r.solved[0].public_solution(r.solved[1]))

    @property
    def preview(self) -> PreviewHorizon:
        return self.solved[0].preview

    @property
    def references(self) -> dict[str, np.ndarray]:
        return self.solved[0].references


class Plan(Mapping):
    """A DCM step's world plan (:meth:`DcmStep.plan`): ``cop``, ``footsteps`` and ``com``, rows
    [x, y], each computed when first read (the loop's advance reads the first two, a log all)."""

    __slots__ = ("step", "chi", "made")
    KEYS = ("cop", "footsteps", "com")

    def __init__(self, step: DcmStep, chi: np.ndarray) -> None:
        self.step, self.chi, self.made = step, chi, {}

    def __getitem__(self, key: str) -> np.ndarray:
        made = self.made.get(key)
        if made is None:
            made = self.made[key] = self._make(key)
        return made

    def start(self) -> tuple[np.ndarray, np.ndarray | None]:
        """The plan's CoP at the end of the first interval and its first footstep (``None``
        when the horizon has none): row 0 of ``cop`` and ``footsteps``, unless the parts are
        made from the first rows alone (what the advance applies: the rest of the horizon's
        plan is made when read), to the bit the parts' rows: ``z_1 = U_d[0, 0] d_1 +
        U_0[0] ĉ_0`` by the operations of :meth:`_make` on floats (row 0 of the product
        ``U_d D`` is that of its one entry, exactly), the footstep the row product
        ``F[:2] P``."""
        made, step, chi = self.made, self.step, self.chi
        (_, _, F, (u, a, b, c)), p0 = step.plan_parts
        cop = made.get("cop")
        if cop is not None:
            cop = cop[0]
        else:
            x, vx, ax, y, vy, ay = step.chi0.tolist()
            dx, dy = chi[:2].tolist()
            cop = np.array([u * dx + (a * x + b * vx + c * ax), u * dy + (a * y + b * vy + c * ay)], dtype=float)
        if not step.M:
            return cop, None
        footsteps = made.get("footsteps")
        return cop, footsteps[0] if footsteps is not None else F[:2] @ chi[2 * step.N:] + p0

    def _make(self, key: str) -> np.ndarray:
        """A part of the plan: the CoP ``U_d D + U_0 Ĉ_0ᵀ``, the last product as the sum of
        ``U_0``'s columns times the state's components, in order (elementwise: what
        :meth:`start` repeats on floats), the footsteps ``F P + 1_M ⊗ p_0``, the CoM the
        expression ``com_position``."""
        step, chi = self.step, self.chi
        N = step.N
        (U_d, (u0, u1, u2), F, _), p0 = step.plan_parts
        if key == "cop":
            C = step.chi0.reshape(2, 3)  # the state's axes as rows: C[:, j] is component j of both
            return U_d @ chi[:2 * N].reshape(N, 2) + (u0 * C[:, 0] + u1 * C[:, 1] + u2 * C[:, 2])
        if key == "footsteps":
            return (F @ chi[2 * N:]).reshape(-1, 2) + p0
        if key == "com":
            return step.expressions["com_position"].value(chi).reshape(-1, 2)
        raise KeyError(key)

    def __contains__(self, key: object) -> bool:  # (Mapping's would compute the part)
        return key in self.KEYS

    def __iter__(self):
        return iter(self.KEYS)

    def __len__(self) -> int:
        return len(self.KEYS)


_CHI = Solution.__dict__["chi"]  # the slot of Solution.chi (SpecSolution makes it when first read)


class SpecSolution(Solution):
    """A solution in the spec's variables ``[Z; P]`` of a solution ``solved`` of the DCM
    step's hierarchy (:meth:`DcmStep.public_solution`): the rows, hence the levels'
    violations and objectives and the active set, are the same, and are ``solved``'s (computed
    when first read there)."""

    __slots__ = ("solved", "step")

    @property
    def chi(self) -> np.ndarray:
        """``[Z; P]``: :meth:`DcmStep.to_cop` of ``solved``'s ``[D; P]`` (computed when first read)."""
        chi = _CHI.__get__(self)
        if chi is None:
            chi = self.step.to_cop(self.solved.chi)
            _CHI.__set__(self, chi)
        return chi

    @chi.setter
    def chi(self, value: np.ndarray | None) -> None:
        _CHI.__set__(self, value)

    @property
    def variables(self) -> dict[str, np.ndarray]:
        """``{"cop": Z, "footsteps": P}`` of :attr:`chi`."""
        if self._variables is None:
            chi, N2 = self.chi, 2 * self.step.N
            self._variables = {"cop": chi[:N2], "footsteps": chi[N2:]}
        return self._variables

    @variables.setter
    def variables(self, value: dict[str, np.ndarray]) -> None:
        self._variables = value

    levels = property(lambda self: self.solved.levels)
    objectives = property(lambda self: self.solved.objectives)
    active_set = property(lambda self: self.solved.active_set)
    stacked_codes = property(lambda self: self.solved.stacked_codes)
    active_codes = property(lambda self: self.solved.active_codes)
    working_codes = property(lambda self: self.solved.working_codes)


def form_dcm_step(preview: PreviewHorizon, cstate: np.ndarray, com_height: float,
                  support_position: np.ndarray, g: float = G) -> DcmStep:
    """The step of :func:`.walking_mpc.form_step` in the DCM parametrisation: the matrices of
    the horizon's shape (:func:`_shape`), the offsets of ``[p_0; ĉ_0]`` made when asked for."""
    w = omega(com_height, g)
    S = preview.derive(("dcm", w), lambda: _shape(preview.shape, w))
    N, M = S.N, S.M
    x0 = np.concatenate((support_position, cstate))  # [p_0; ĉ_0]
    p0, c0 = x0[:2], x0[2:]
    expressions = Expressions(_FACTORIES, (S, x0, p0))
    references, regions = walk_bounds_and_references(preview)
    return DcmStep(N, M, expressions, references, regions, w, {"dcm": 2 * N, "footsteps": 2 * M},
                   {"dcm": DCM_LAYOUT, "footsteps": XY_STEPS}, preview, None,
                   cop_map=expressions["cop_local"], chi0=c0, height_gravity=(com_height, g), plan_parts=(S.plan, p0))


class _SpecForm:
    """The expressions of a DCM step in the spec's variables (:func:`.walking_mpc.form_step`
    of ``args``), formed when first called: the context of its public step's expressions
    (:meth:`DcmStep.public`; an object, not a closure over the step: no reference cycle)."""

    __slots__ = ("args", "made")

    def __init__(self, args: tuple) -> None:
        self.args, self.made = args, None

    def __call__(self) -> Expressions:
        if self.made is None:
            self.made = form_step(*self.args).expressions
        return self.made


class DcmWalkingModel(WalkingModel):
    """WPG v.04 solved in the DCM parametrisation: the same plant and loop; each step is
    condensed by :func:`form_dcm_step`, and its record holds the solution and step in the
    spec's variables ``[Z; P]`` (:meth:`DcmStep.spec_record`; the hot start keeps the
    solver's own, shifted); the record's ``solved`` is the solver's ``(DcmStep, Solution)``
    (the loop's ``hierarchy`` is that step's)."""

    def _condense(self, preview: PreviewHorizon) -> DcmStep:
        st = self.state
        return form_dcm_step(preview, st.cstate, st.com_height, st.support_position(), self.config.gravity)


def dcm_model(config, initial, references) -> WalkingModel:
    """The WPG v.04 model of ``config.parametrisation`` (``auto`` resolved by
    :func:`parametrisation` from the horizon and the initial CoM height)."""
    w = omega(initial.com_height, config.gravity)
    choice = parametrisation(config.parametrisation, config.N, config.T_ms / 1000, w)
    return (DcmWalkingModel if choice == "dcm" else WalkingModel)(config, initial, references)
