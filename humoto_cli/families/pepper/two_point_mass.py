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

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ...mpc.condensing import condense, condense_output, condense_time_invariant
from ...mpc.kronecker import block_diag, block_kron
from ...mpc.triple_integrator import from_jerk_law, integrate_jerk, jerk_matrices, triple_integrator, velocity_and_relative_position
from ...mpc.affine import INTERVAL, XY_INTERVALS, Affine, Expressions, Layout
from ...mpc.frames import rotations

VERSIONS = ("basic", "v1", "v1_sparse", "v2", "v3")
#: a mass's state at each interval's end, rows (axis, derivative): [x ẋ ẍ y ẏ ÿ]
MASS_STATE = Layout(INTERVAL, 6, ("x", "vx", "ax", "y", "vy", "ay"))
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

    @property
    def N(self) -> int:
        return self.thetas.size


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
    """Everything one control step's tasks are built from (see :mod:`humoto_cli.spec.program`)."""

    N: int
    version: str
    variables: dict[str, int]
    expressions: Expressions
    references: dict[str, np.ndarray]
    regions: dict[str, tuple[np.ndarray, np.ndarray]]
    horizon: Horizon | None = None  # what the step was condensed over

    @property
    def layouts(self) -> dict[str, Layout]:
        """Every variable block holds the controls of each interval: it recedes by one."""
        return {name: Layout(INTERVAL, size // self.N) for name, size in self.variables.items()}


def _variables(version: str, N: int) -> dict[str, int]:
    if version == "v1_sparse":
        return {"base_velocity": 2 * N, "body_jerk": 2 * N}
    return {"jerks" if version == "basic" else "controls": 4 * N}


def _select(rows: np.ndarray, n: int) -> Affine:
    """The variables ``rows`` (a selection: simple bounds for the core)."""
    M = np.zeros((rows.size, n))
    M[np.arange(rows.size), rows] = 1.0
    return Affine(M, np.zeros(rows.size), XY_INTERVALS)


def form_step(version: str, model: TwoPointMass, horizon: Horizon, base: np.ndarray, body: np.ndarray,
              limits: Limits) -> PepperStep:
    """Condense ``version`` over ``horizon`` from the states ``base, body`` (each ``(2, 3)``:
    axis, derivative; world frame)."""
    N, T = horizon.N, horizon.T
    n = 4 * N
    if version == "v1_sparse":
        S = _separated(T, N)
        xs, xd = base.ravel(), body.ravel()
        zeros = np.zeros((6 * N, 2 * N))
        base_state = Affine(np.hstack([S.Usu, zeros]), S.Usx @ xs, MASS_STATE)  # rows (k, axis, derivative)
        body_state = Affine(np.hstack([zeros, S.Udu]), S.Udx @ xd, MASS_STATE)
        base_jerk = Affine(np.hstack([S.Oju, np.zeros((2 * N, 2 * N))]), S.Ojx @ xs, XY_INTERVALS)
        body_jerk = _select(np.arange(2 * N, 4 * N), n)
        controls_base = np.arange(2 * N)  # the base velocities
        controls_body = np.arange(2 * N, 4 * N)
    else:
        C = _dense(version, model, T, horizon.thetas) if version == "v2" else _dense_invariant(version, model, T, N)
        x0 = np.concatenate([base[0], body[0], base[1], body[1]])  # (s^x, d^x, s^y, d^y)
        X = Affine(C.Uu, C.Ux @ x0)
        rows = 12 * np.arange(N)[:, None, None] + 6 * np.arange(2)[None, :, None] + np.arange(3)[None, None, :]
        base_state = X.rows(rows.ravel(), MASS_STATE)
        body_state = X.rows(rows.ravel() + 3, MASS_STATE)
        jr = (4 * np.arange(N)[:, None] + 2 * np.arange(2)).ravel()  # jerk rows of s^x, s^y
        J = Affine(C.Ou, C.Ox @ x0)
        base_jerk = J.rows(jr, XY_INTERVALS)
        body_jerk = J.rows(jr + 1, XY_INTERVALS)
        controls_base, controls_body = jr, jr + 1  # controls are ordered like the jerks
    Dps, Dpd = model.cop_rows()
    deriv = lambda state, d: state.rows(slice(d, None, 3), XY_INTERVALS)  # noqa: E731
    Rt = block_diag(np.transpose(rotations(horizon.thetas), (0, 2, 1)))

    def cop_offset(e):
        Ps, Pd = np.kron(np.eye(2 * N), Dps[None]), np.kron(np.eye(2 * N), Dpd[None])  # rows (k, axis)
        return Affine(Ps @ base_state.M + Pd @ body_state.M, Ps @ base_state.m + Pd @ body_state.m, XY_INTERVALS)

    def body_offset(e):
        rel = e["body_position"] - e["base_position"]
        return Affine(Rt @ rel.M, Rt @ rel.m, XY_INTERVALS)

    factories = {
        "base_position": lambda e: deriv(base_state, 0), "base_velocity": lambda e: deriv(base_state, 1),
        "base_acceleration": lambda e: deriv(base_state, 2), "base_jerk": lambda e: base_jerk,
        "body_position": lambda e: deriv(body_state, 0), "body_velocity": lambda e: deriv(body_state, 1),
        "body_acceleration": lambda e: deriv(body_state, 2), "body_jerk": lambda e: body_jerk,
        "cop_offset": cop_offset, "body_offset": body_offset,
        "cop": lambda e: e["base_position"] + e["cop_offset"],
    }
    # where a control is a physical quantity, that expression is the selection of it
    if version == "basic":
        factories["base_jerk"] = lambda e: _select(controls_base, n)
        factories["body_jerk"] = lambda e: _select(controls_body, n)
    else:  # every other version controls the base by its velocity
        factories["base_velocity"] = lambda e: _select(controls_base, n)
    if version == "v2":
        factories["body_offset"] = lambda e: _select(controls_body, n)
    elif version == "v3":
        factories["cop_offset"] = lambda e: _select(controls_body, n)
    tile = lambda v: np.tile(np.asarray(v, dtype=float), N)  # noqa: E731
    c, v, a = limits.cop_half_side, limits.velocity, limits.acceleration
    return PepperStep(
        N, version, _variables(version, N), Expressions(factories),
        references={"base_velocity_ref": horizon.velocity_ref.ravel(), "base_position_ref": horizon.position_ref.ravel()},
        regions={"cop_support": (tile([-c, -c]), tile([c, c])), "base_velocity_limits": (tile([-v, -v]), tile([v, v])),
                 "base_acceleration_limits": (tile([-a, -a]), tile([a, a])),
                 "body_offset_limits": (tile(limits.body_lower), tile(limits.body_upper))})


def advance(base: np.ndarray, body: np.ndarray, base_jerk: np.ndarray, body_jerk: np.ndarray,
            Ts: float) -> tuple[np.ndarray, np.ndarray]:
    """The states after ``Ts`` s under constant jerks ``[x, y]`` (3.14): every version moves
    the robot by the jerks its controls imply in the first interval."""
    return integrate_jerk(base, base_jerk, Ts), integrate_jerk(body, body_jerk, Ts)
