"""Pepper's two-point-mass model (manual Part III ch.1) in every control parametrisation of
the manual, condensed over a preview horizon.

Two point masses at constant heights: the base ``s`` (mass ``m_s``, height ``h_s``) and the
upper body ``d`` (``m_d``, ``h_d``), each a triple integrator per axis, state
``(c, ċ, c̈)`` in metres and seconds, world axes (x forward at yaw 0, y left, z up).
With ``M = m_s + m_d`` the CoP relative to the base is, per axis (1.27)-(1.33),

    p - c_s = D_ps x_s + D_pd x_d,   D_ps = [-m_d, 0, -m_s h_s/g] / M,
                                     D_pd = [ m_d, 0, -m_d h_d/g] / M.

Versions (``u_k`` = the controls of interval ``k``, per axis):

* ``basic`` (1.5): the four jerks ``(c⃛_s, c⃛_d)``.
* ``v1`` (1.6): ``(ċ_{s,k+1}, c⃛_d)``: the base by its next velocity (simple bounds on it).
* ``v1_sparse`` (1.7): v1 with the variables separated, ``Υ = [Υ_s; Υ_d]`` (1.61)-(1.62),
  and each subsystem condensed on its own for one axis and lifted by ``I_2 ⊠`` (1.67)-(1.72),
  as the original code does.  The same problem as v1, permuted.
* ``v2`` (1.8): ``(ċ_{s,k+1}, o_{k+1})`` with ``o = R(θ)ᵀ (c_d - c_s)`` the body relative to
  the base in the base frame at the end of the interval.  The manual's intermediate step 2
  uses global axes; here the offset is rotated so that the body bounds, which are in the base
  frame (1.20), are simple bounds as the title of 1.8 says.  The jerk law of the body is the
  one of :func:`~humoto_cli.mpc.triple_integrator.velocity_and_relative_position` with the
  global offset ``R(θ) o``.
* ``v3`` (1.9): ``(ċ_{s,k+1}, z_{k+1})`` with ``z = p - c_s`` the CoP relative to the base in
  global axes (the manual's ``^{S_k}p``, 1.27: the square bound does not depend on the
  heading).  The body jerk that reaches ``z_{k+1}`` solves
  ``z = D_ps x_{s,k+1} + D_pd (A_j x_d + B_j c⃛_d)`` (Listing 1.5).

Every version is written as a *jerk law* ``c⃛_k = D x_k + E u_k`` of its four integrators
(state per interval ``(x_s^x, x_d^x, x_s^y, x_d^y)``, controls in the order of (1.6)), which
gives ``A_k, B_k`` (:func:`~humoto_cli.mpc.triple_integrator.from_jerk_law`), the condensed
states (3.7) and the condensed jerks (3.6).  The physical expressions (positions, velocities,
accelerations, jerks, CoP) are then the same for every version; where a version's control *is*
a quantity (v1's base velocity, v2's body offset, v3's CoP offset, the basic version's
jerks), that expression is the selection of the variables, so the core treats its bounds as
simple bounds.

Heading: prescribed, ``θ_{k+1} = θ_k + ω_k T`` from the current yaw (the original's preview
horizon); ``R(θ)`` rotates base-frame vectors to the world.

Manual typos settled here: (1.12), (1.15), (1.18) bound the inscribed square by ``√2 r``;
the square inscribed in a circle of radius ``r`` has half-side ``r/√2`` (the original code
uses ``r/√2``).  (1.6) names the basic controls ``c̈`` (they are jerks, (1.9)); (1.9) prints
the last entry of ``B`` as ``T`` for ``T_k``; (1.28) writes ``m_c`` for ``m_s``; (1.31) is
garbled (it is ``diag([1, 0, 0, 0, 0, 0])``); (1.20) bounds ``c_s - c_d``, here the body
relative to the base ``c_d - c_s`` (the bounds of the original are symmetric).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ...mpc.condensing import condense, condense_output, condense_time_invariant
from ...mpc.kronecker import block_kron
from ...mpc.triple_integrator import from_jerk_law, integrate_jerk, jerk_matrices, triple_integrator, velocity_and_relative_position
from ...mpc.affine import INTERVAL, XY_INTERVALS, Affine, Layout
from ...mpc.frames import rotations

VERSIONS = ("basic", "v1", "v1_sparse", "v2", "v3")
_I2 = np.eye(2)


@dataclass(frozen=True)
class TwoPointMass:
    """Masses (kg), constant CoM heights (m) and gravity (m/s²)."""

    base_mass: float
    body_mass: float
    base_height: float
    body_height: float
    gravity: float = 9.8

    def cop_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """``D_ps, D_pd`` (1.33): ``p - c_s = D_ps x_s + D_pd x_d`` per axis."""
        ms, md, g = self.base_mass, self.body_mass, self.gravity
        M = ms + md
        return (np.array([-md, 0.0, -ms * self.base_height / g]) / M,
                np.array([md, 0.0, -md * self.body_height / g]) / M)

    def cop_offset(self, base: np.ndarray, body: np.ndarray) -> np.ndarray:
        """``p - c_s`` [x, y] of states ``base, body`` (each ``(2, 3)``: axis, derivative)."""
        Dps, Dpd = self.cop_rows()
        return base @ Dps + body @ Dpd


# -- jerk laws -----------------------------------------------------------------------------
def _axis_law(version: str, model: TwoPointMass, T: float) -> tuple[np.ndarray, np.ndarray]:
    """One axis: ``(c⃛_s, c⃛_d) = D (x_s, x_d) + E (u_s, u_d)``, ``D`` 2x6, ``E`` 2x2."""
    D, E = np.zeros((2, 6)), np.zeros((2, 2))
    if version == "basic":
        return D, np.eye(2)
    vel = triple_integrator(T, "velocity")
    D[0, :3], E[0, 0] = vel.D[0], vel.E[0, 0]
    if version in ("v1", "v1_sparse"):
        E[1, 1] = 1.0
    elif version == "v2":
        rel = velocity_and_relative_position(T)
        D[1], E[1] = rel.D[1], rel.E[1]
    elif version == "v3":
        Dps, Dpd = model.cop_rows()
        Aj, Bj = jerk_matrices(T)
        k = 1.0 / (Dpd @ Bj[:, 0])  # z_{k+1} = Dps (A_v x_s + B_v u_s) + Dpd (A_j x_d + B_j c⃛_d)
        D[1, :3] = -k * (Dps @ vel.A)
        D[1, 3:] = -k * (Dpd @ Aj)
        E[1] = [-k * (Dps @ vel.B[:, 0]), k]
    else:
        raise ValueError(f"unknown version {version!r} (choose from {', '.join(VERSIONS)})")
    return D, E


def jerk_law(version: str, model: TwoPointMass, T: float, theta_next: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Both axes, integrators ``(s^x, d^x, s^y, d^y)``: ``D`` 4x12, ``E`` 4x4.  Only v2
    depends on the heading at the interval's end, ``theta_next`` (it couples the axes)."""
    Da, Ea = _axis_law(version, model, T)
    D, E = np.kron(_I2, Da), np.kron(_I2, Ea)
    if version == "v2":  # the offset control is in the base frame: global offset = R(θ) o
        R = rotations([theta_next])[0]
        for a in range(2):
            for b in range(2):
                E[2 * a + 1, 2 * b + 1] = Ea[1, 1] * R[a, b]
    return D, E


# -- condensed horizon ---------------------------------------------------------------------
@dataclass(frozen=True)
class _Dense:
    Ux: np.ndarray  # (12N, 12)
    Uu: np.ndarray  # (12N, 4N)
    Ox: np.ndarray  # jerks (4N, 12)
    Ou: np.ndarray  # (4N, 4N)


def _dense(version: str, model: TwoPointMass, T: float, thetas: np.ndarray) -> _Dense:
    laws = [jerk_law(version, model, T, th) for th in thetas]
    parts = [from_jerk_law(D, E, T, T) for D, E in laws]
    Ux, Uu = condense([p.A for p in parts], [p.B for p in parts])
    Ox, Ou = condense_output([D for D, _ in laws], [E for _, E in laws], Ux, Uu)
    return _Dense(Ux, Uu, Ox, Ou)


@lru_cache(maxsize=32)
def _dense_invariant(version: str, model: TwoPointMass, T: float, N: int) -> _Dense:
    """Versions whose model does not depend on the heading: condensed once per (T, N)."""
    out = _dense(version, model, T, np.zeros(N))
    for a in vars(out).values():
        a.setflags(write=False)
    return out


@dataclass(frozen=True)
class _Separated:
    """v1_sparse: ``I_2 ⊠`` the one-axis condensed base (velocity control) and body (jerk)."""

    Usx: np.ndarray  # (6N, 6)
    Usu: np.ndarray  # (6N, 2N)
    Udx: np.ndarray
    Udu: np.ndarray
    Ojx: np.ndarray  # base jerks (2N, 6)
    Oju: np.ndarray  # (2N, 2N)


@lru_cache(maxsize=32)
def _separated(T: float, N: int) -> _Separated:
    vel, jerk = triple_integrator(T, "velocity"), triple_integrator(T, "jerk")
    Usx, Usu = condense_time_invariant(vel.A, vel.B, N)  # (1.63), (1.67)-(1.69)
    Udx, Udu = condense_time_invariant(jerk.A, jerk.B, N)  # (1.64)
    Ojx, Oju = condense_output([vel.D] * N, [vel.E] * N, Usx, Usu)  # (1.66), (1.72)
    out = _Separated(block_kron(_I2, Usx, (3, 3)), block_kron(_I2, Usu, (3, 1)),
                     block_kron(_I2, Udx, (3, 3)), block_kron(_I2, Udu, (3, 1)),
                     block_kron(_I2, Ojx, (1, 3)), block_kron(_I2, Oju, (1, 1)))
    for a in vars(out).values():
        a.setflags(write=False)
    return out


@dataclass(frozen=True)
class Horizon:
    """What the controller previews from the current state: ``N`` intervals of ``T`` s, the
    heading at the end of each (rad), the references and bounds of each (world frame)."""

    T: float
    thetas: np.ndarray  # θ_{k+1}, (N,)
    velocity_ref: np.ndarray  # (N, 2) m/s
    position_ref: np.ndarray  # (N, 2) m
    headings: np.ndarray | None = None  # (N, 2) [cos θ_{k+1}, sin θ_{k+1}] when known (the motion plan has them)

    @property
    def N(self) -> int:
        return self.thetas.size

    def rotation(self) -> np.ndarray:
        """``[cos θ_{k+1}, sin θ_{k+1}]`` (N, 2)."""
        if self.headings is None:
            return np.exp(1j * self.thetas).view(float).reshape(-1, 2)
        return self.headings


@dataclass(frozen=True)
class Limits:
    """Bounds of the tasks (robot parameters): CoP square half-side ``r/√2``, nominal base
    velocity and acceleration per axis ``v̄/√2, ā/√2`` (the squares inscribed in the circles),
    body offset in the base frame."""

    cop_half_side: float
    velocity: float
    acceleration: float
    body_lower: np.ndarray  # (2,)
    body_upper: np.ndarray


#: expressions of the model at every step (2N rows each, [x, y] per interval end)
EXPRESSIONS = {
    "base_position": "base CoM position at the end of each interval (world, m)",
    "base_velocity": "base velocity (world, m/s)",
    "base_acceleration": "base acceleration (world, m/s²)",
    "base_jerk": "base jerk during each interval (world, m/s³)",
    "body_position": "body CoM position [x, y] (world, m)",
    "body_velocity": "body velocity (world, m/s)",
    "body_acceleration": "body acceleration (world, m/s²)",
    "body_jerk": "body jerk during each interval (world, m/s³)",
    "cop": "CoP (world, m)",
    "cop_offset": "CoP relative to the base p - c_s (world axes, m)",
    "body_offset": "body relative to the base R(θ)ᵀ (c_d - c_s) (base frame, m)",
}
REGIONS = {
    "cop_support": "the square inscribed in the support circle: |p - c_s| <= r/√2 per axis",
    "base_velocity_limits": "nominal base velocity square ±v̄/√2 per axis",
    "base_acceleration_limits": "nominal base acceleration square ±ā/√2 per axis",
    "body_offset_limits": "body offset bounds in the base frame",
}
REFERENCES = {
    "base_velocity_ref": "the motion's base velocity, rotated to the world by θ_{k+1} (m/s)",
    "base_position_ref": "the motion's base position (world, m)",
}


@dataclass
class PepperStep:
    """Everything one control step's tasks are built from (see :mod:`humoto_cli.spec.program`).

    The expressions' matrices ``M`` that do not change from step to step (all but v2's and
    the body offset's, which turn with the heading) are the same read-only arrays at every
    step, as are the regions, ``variables`` and ``layouts``; per step only the offsets ``m``
    (a product of the state), the body offset's rotation (made when asked for) and the
    references are new.
    ``fresh`` names the expressions whose matrices are new arrays at every step (v2: all of
    them), never seen again: :mod:`humoto_cli.spec.structure` keeps no structure of them by
    identity."""

    N: int
    version: str
    variables: dict[str, int]
    expressions: Mapping[str, Affine]
    references: dict[str, np.ndarray]
    regions: dict[str, tuple[np.ndarray, np.ndarray]]
    horizon: Horizon | None = None  # what the step was condensed over
    condensed: Condensed | None = field(default=None, repr=False)
    offsets: np.ndarray | None = field(default=None, repr=False)  # m of every expression (:class:`Condensed` rows)
    fresh: frozenset[str] = frozenset()

    @property
    def layouts(self) -> dict[str, Layout]:
        """Every variable block holds the controls of each interval: it recedes by one."""
        if self.condensed is not None:
            return self.condensed.layouts
        return {name: Layout(INTERVAL, size // self.N) for name, size in self.variables.items()}

    def values(self, chi: np.ndarray) -> dict[str, np.ndarray]:
        """The planned base and body positions and the CoP over the horizon at ``chi`` (2N
        each, [x, y] per interval; the log's plan): one product."""
        c = self.condensed
        v = c.planned @ chi + self.offsets[:c.planned.shape[0]]
        return {name: v[c.slices[name]] for name in PLANNED}

    def command(self, chi: np.ndarray) -> np.ndarray:
        """The base and body jerks [x, y] of the first interval at ``chi`` (4,): what the
        robot applies."""
        c = self.condensed
        return c.M_command @ chi + self.offsets[c.command_rows]


def _variables(version: str, N: int) -> dict[str, int]:
    if version == "v1_sparse":
        return {"base_velocity": 2 * N, "body_jerk": 2 * N}
    return {"jerks" if version == "basic" else "controls": 4 * N}


def _select(rows: np.ndarray, n: int) -> Affine:
    """The variables ``rows`` (a selection: simple bounds for the core)."""
    M = np.zeros((rows.size, n))
    M[np.arange(rows.size), rows] = 1.0
    return Affine(M, np.zeros(rows.size), XY_INTERVALS)


#: what :meth:`PepperStep.values` evaluates (the plan of the log), the first rows of the tables
PLANNED = ("base_position", "body_position", "cop")
#: the model's expressions in the order of the rows of :class:`Condensed`
_ORDER = PLANNED + ("base_jerk", "body_jerk", "base_velocity", "base_acceleration", "body_velocity", "body_acceleration",
                    "cop_offset", "body_offset")
assert set(_ORDER) == set(EXPRESSIONS)
#: the state the tables multiply: ``base.ravel()`` then ``body.ravel()`` (each ``(2, 3)``: axis, derivative)
STATE_SIZE = 12
#: the dense versions' state order ``(s^x, d^x, s^y, d^y)`` as positions in that vector
_DENSE_STATE = np.array([0, 1, 2, 6, 7, 8, 3, 4, 5, 9, 10, 11])


def _combined(version: str, model: TwoPointMass, T: float, N: int, thetas: np.ndarray | None) -> dict[str, Affine]:
    """Every expression as the linear map ``[M | G]`` of the controls and the state ``x``
    (:data:`STATE_SIZE`): ``value = M chi + G x``; the body offset unrotated (``c_d - c_s``)
    unless it is a control (v2)."""
    n = 4 * N
    w = n + STATE_SIZE
    if version == "v1_sparse":
        S = _separated(T, N)
        z6, z2 = np.zeros((6 * N, 6)), np.zeros((6 * N, 2 * N))
        base_state = Affine(np.hstack([S.Usu, z2, S.Usx, z6]), np.zeros(6 * N))  # rows (k, axis, derivative)
        body_state = Affine(np.hstack([z2, S.Udu, z6, S.Udx]), np.zeros(6 * N))
        base_jerk = Affine(np.hstack([S.Oju, np.zeros((2 * N, 2 * N)), S.Ojx, np.zeros((2 * N, 6))]), np.zeros(2 * N), XY_INTERVALS)
        body_jerk = _select(np.arange(2 * N, 4 * N), w)
        controls_base = np.arange(2 * N)  # the base velocities
        controls_body = np.arange(2 * N, 4 * N)
    else:
        C = _dense(version, model, T, thetas) if version == "v2" else _dense_invariant(version, model, T, N)
        Gx, Gj = np.zeros((12 * N, STATE_SIZE)), np.zeros((4 * N, STATE_SIZE))
        Gx[:, _DENSE_STATE], Gj[:, _DENSE_STATE] = C.Ux, C.Ox
        X = Affine(np.hstack([C.Uu, Gx]), np.zeros(12 * N))
        rows = 12 * np.arange(N)[:, None, None] + 6 * np.arange(2)[None, :, None] + np.arange(3)[None, None, :]
        base_state = X.rows(rows.ravel())
        body_state = X.rows(rows.ravel() + 3)
        jr = (4 * np.arange(N)[:, None] + 2 * np.arange(2)).ravel()  # jerk rows of s^x, s^y
        Jk = Affine(np.hstack([C.Ou, Gj]), np.zeros(4 * N))
        base_jerk = Jk.rows(jr, XY_INTERVALS)
        body_jerk = Jk.rows(jr + 1, XY_INTERVALS)
        controls_base, controls_body = jr, jr + 1  # controls are ordered like the jerks
    Dps, Dpd = model.cop_rows()
    deriv = lambda state, d: state.rows(slice(d, None, 3), XY_INTERVALS)  # noqa: E731
    Ps, Pd = np.kron(np.eye(2 * N), Dps[None]), np.kron(np.eye(2 * N), Dpd[None])  # rows (k, axis)
    e = {"base_position": deriv(base_state, 0), "base_velocity": deriv(base_state, 1), "base_acceleration": deriv(base_state, 2),
         "base_jerk": base_jerk, "body_position": deriv(body_state, 0), "body_velocity": deriv(body_state, 1),
         "body_acceleration": deriv(body_state, 2), "body_jerk": body_jerk,
         "cop_offset": Affine(Ps @ base_state.M + Pd @ body_state.M, np.zeros(2 * N), XY_INTERVALS)}
    e["body_offset"] = e["body_position"] - e["base_position"]  # rotated to the base frame at every step
    # where a control is a physical quantity, that expression is the selection of it
    if version == "basic":
        e["base_jerk"], e["body_jerk"] = _select(controls_base, w), _select(controls_body, w)
    else:  # every other version controls the base by its velocity
        e["base_velocity"] = _select(controls_base, w)
    if version == "v2":
        e["body_offset"] = _select(controls_body, w)
    elif version == "v3":
        e["cop_offset"] = _select(controls_body, w)
    e["cop"] = e["base_position"] + e["cop_offset"]
    return e


#: :attr:`PepperStep.fresh`: the body offset turns with the heading; v2's tables are made per step
_ROTATED, _ALL = frozenset({"body_offset"}), frozenset(EXPRESSIONS)


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


class Condensed:
    """A version's condensed model for a horizon of ``N`` intervals of ``T`` s (v2: and its
    headings), made once: every expression's matrix ``M`` of the controls and ``G`` of the
    state, stacked in the order of :data:`_ORDER`.  A step (:meth:`form_step`) is then the product
    ``G x`` of the current state, the rotation of the body offset by the headings (its rows
    and offsets: ``R(θ_{k+1})ᵀ``) and the references: no condensing, no matrix made anew."""

    def __init__(self, version: str, model: TwoPointMass, T: float, N: int, thetas: np.ndarray | None = None) -> None:
        if version not in VERSIONS:
            raise ValueError(f"unknown version {version!r} (choose from {', '.join(VERSIONS)})")
        self.version, self.model, self.T, self.N = version, model, T, N
        n = self.n = 4 * N
        e = _combined(version, model, T, N, thetas)
        C = np.vstack([e[name].M for name in _ORDER])  # [M | G]
        rows = 2 * N
        self.slices = {name: slice(i * rows, (i + 1) * rows) for i, name in enumerate(_ORDER)}
        self.M_all = _readonly(np.ascontiguousarray(C[:, :n]))
        self.G = _readonly(np.ascontiguousarray(C[:, n:]))
        self.M = {name: self.M_all[sl] for name, sl in self.slices.items()}
        self.planned = self.M_all[:len(PLANNED) * rows]
        # the command: the first interval's base and body jerks [x, y]
        self.command_rows = _readonly(np.concatenate([np.arange(2) + self.slices[name].start for name in ("base_jerk", "body_jerk")]))
        self.M_command = _readonly(self.M_all[self.command_rows])
        #: the body offset turns with the heading (but for v2, where it is a control)
        self.rotated = version != "v2"
        if self.rotated:
            # rows (k, axis) of [M | G] of r = c_d - c_s: R(θ)ᵀ r = cos θ r + sin θ (r_y, -r_x) per
            # interval, one product [cos θ_k, sin θ_k] [r_k; (r_y, -r_x)_k] per interval (the
            # controls' columns and the state's apart, each contiguous)
            U = C[self.slices["body_offset"]].reshape(N, 2, -1)
            UV = np.empty((N, 2) + U.shape[1:])
            UV[:, 0], UV[:, 1, 0], UV[:, 1, 1] = U, U[:, 1], -U[:, 0]
            self._UV_M = _readonly(np.ascontiguousarray(UV[..., :n]).reshape(N, 2, -1))
            self._UV_G = _readonly(np.ascontiguousarray(UV[..., n:]).reshape(N, 2, -1))
        self.variables = _variables(version, N)
        self.layouts = {name: Layout(INTERVAL, size // N) for name, size in self.variables.items()}

    def rotate(self, headings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``M`` ``(2N, n)`` and ``G`` ``(2N, 12)`` of the body offset ``R(θ_{k+1})ᵀ (c_d - c_s)``
        at the ``headings`` ``[cos θ_{k+1}, sin θ_{k+1}]`` (N, 2), read-only and each
        contiguous (a compiled structure copies ``M`` into its rows)."""
        h, rows = headings.reshape(self.N, 1, 2), 2 * self.N
        return (_readonly(np.matmul(h, self._UV_M)).reshape(rows, -1),
                _readonly(np.matmul(h, self._UV_G)).reshape(rows, -1))

    def form_step(self, horizon: Horizon, x: np.ndarray, regions: dict[str, tuple[np.ndarray, np.ndarray]]) -> PepperStep:
        """The step from the state ``x`` (:data:`STATE_SIZE`) over ``horizon`` with the
        tasks' ``regions`` (:func:`regions`)."""
        m = self.G @ x
        turned = (horizon.rotation(), x) if self.rotated else None
        return PepperStep(self.N, self.version, self.variables, _StepExpressions(self, m, turned),
                          {"base_velocity_ref": horizon.velocity_ref.ravel(), "base_position_ref": horizon.position_ref.ravel()},
                          regions, horizon, self, m, _ROTATED if self.rotated else _ALL)


class _StepExpressions(Mapping):
    """A step's expressions, each an :class:`Affine` made when first asked for.  The body
    offset's (when it turns: ``turned``, the headings and the state) is made anew at every
    ask and not kept: the step's structure copies its rows into its level
    (:mod:`humoto_cli.spec.structure`), and a run's records, which keep their steps, do not
    keep them twice."""

    __slots__ = ("_c", "_m", "_turned", "_made")

    def __init__(self, condensed: Condensed, m: np.ndarray, turned: tuple[np.ndarray, np.ndarray] | None) -> None:
        self._c, self._m, self._turned, self._made = condensed, m, turned, {}

    def __getitem__(self, name: str) -> Affine:
        if name == "body_offset" and self._turned is not None:
            headings, x = self._turned
            M, G = self._c.rotate(headings)
            return Affine(M, G @ x, XY_INTERVALS)
        made = self._made.get(name)
        if made is None:
            sl = self._c.slices[name]
            made = self._made[name] = Affine(self._c.M[name], self._m[sl], XY_INTERVALS)
        return made

    def __contains__(self, name) -> bool:
        return name in EXPRESSIONS

    def __iter__(self):
        return iter(EXPRESSIONS)

    def __len__(self) -> int:
        return len(EXPRESSIONS)


@lru_cache(maxsize=32)
def condensed(version: str, model: TwoPointMass, T: float, N: int) -> Condensed:
    """The tables of a version whose model does not depend on the heading (all but v2)."""
    return Condensed(version, model, T, N)


def regions(limits: Limits, N: int) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The tasks' regions over ``N`` intervals (read-only: the same at every step)."""
    tile = lambda v: _readonly(np.tile(np.asarray(v, dtype=float), N))  # noqa: E731
    c, v, a = limits.cop_half_side, limits.velocity, limits.acceleration
    return {"cop_support": (tile([-c, -c]), tile([c, c])), "base_velocity_limits": (tile([-v, -v]), tile([v, v])),
            "base_acceleration_limits": (tile([-a, -a]), tile([a, a])),
            "body_offset_limits": (tile(limits.body_lower), tile(limits.body_upper))}


def state_vector(base: np.ndarray, body: np.ndarray) -> np.ndarray:
    """The state :class:`Condensed` multiplies: ``base.ravel()`` then ``body.ravel()``."""
    return np.concatenate((base.ravel(), body.ravel()))


def form_step(version: str, model: TwoPointMass, horizon: Horizon, base: np.ndarray, body: np.ndarray,
              limits: Limits) -> PepperStep:
    """Condense ``version`` over ``horizon`` from the states ``base, body`` (each ``(2, 3)``:
    axis, derivative; world frame)."""
    N, T = horizon.N, horizon.T
    c = Condensed(version, model, T, N, horizon.thetas) if version == "v2" else condensed(version, model, T, N)
    return c.form_step(horizon, state_vector(base, body), regions(limits, N))


def advance(base: np.ndarray, body: np.ndarray, base_jerk: np.ndarray, body_jerk: np.ndarray,
            Ts: float) -> tuple[np.ndarray, np.ndarray]:
    """The states after ``Ts`` s under constant jerks ``[x, y]`` (3.14): every version moves
    the robot by the jerks its controls imply in the first interval."""
    return integrate_jerk(base, base_jerk, Ts), integrate_jerk(body, body_jerk, Ts)
