"""Point-mass models with coplanar contacts (manual Part II 1.1).

State ``ĉ = (c^x, dc^x, ddc^x, c^y, dc^y, ddc^y)`` (1.3) of the CoM in the ground plane (m,
m/s, m/s²); the CoP is ``z = c - ddc / ω²`` with ``ω = sqrt(g / c^z)`` (1.11).  Intervals have
their own length ``T_k`` (s) and ``ω_k``.  Every matrix is ``I_2 ⊗`` its one-axis version.

* :func:`jerk_model`: piece-wise constant jerk (1.9)-(1.11);
* :func:`cop_velocity_model`: piece-wise constant CoP velocity, exact discretisation
  (1.12)-(1.16): ``A = exp(A_c T)``, ``B = ∫_0^T exp(A_c t) dt B_c`` with
  ``A_c = [[0,1,0],[0,0,1],[0,ω²,0]]``, ``B_c = [0, 0, -ω²]`` (``dddc = ω² (dc - dz)``);
* :func:`cop_position_model`: the same with the CoP at the end of the interval as control
  (1.17)-(1.27): ``A = Ã - B̃ D̃ / T``, ``B = B̃ / T``, ``D = -D̃ / T``, ``E = I / T``.

Manual typos (the code follows the derivations): (1.10) writes ``T`` for ``T_k`` in ``B``;
(1.13) lacks the sixth row ``[0 0 0 0 0 1]`` of the continuous ``A``; (1.15) carries a stray
line and (1.16) writes ``ω`` for ``ω_k``; (1.25) prints ``sin`` for ``sh`` and, in its last
entry, ``ω_k² T_k`` for ``ω_k T_k`` (the x block has ``ω_k T_k``; the entry is dimensionless);
(1.26) repeats the row ``-(ch - 1) / T_k``; (1.4) prints the second row of ``I_v`` with five
entries (it is ``[0 0 0 0 1 0]``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...mpc.triple_integrator import jerk_matrices

#: gravity (m/s²) as in the original Humoto (constants.h)
G = 9.8
_I2 = np.eye(2)

# selection matrices (1.4)-(1.5) over ĉ
I_P = np.kron(_I2, [[1.0, 0.0, 0.0]])
I_V = np.kron(_I2, [[0.0, 1.0, 0.0]])
I_A = np.kron(_I2, [[0.0, 0.0, 1.0]])
I_PV = np.kron(_I2, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def two_axes(M: np.ndarray) -> np.ndarray:
    """``I_2 ⊗ M`` for a small block (``np.kron`` costs more than the model itself)."""
    p, q = M.shape
    out = np.zeros((2 * p, 2 * q))
    out[:p, :q] = M
    out[p:, q:] = M
    return out


def omega(com_height: float, g: float = G) -> float:
    """``ω = sqrt(g / c^z)`` (1/s)."""
    x = g / com_height
    return math.sqrt(x) if x >= 0.0 else float(np.sqrt(x))  # (the same rounding; NaN below 0 as NumPy has it)


@dataclass(frozen=True)
class PointMassModel:
    """``ĉ_{k+1} = A ĉ_k + B u_k``; the CoP ``z_{k+1} = D ĉ_{k+1}`` (jerk and CoP-velocity
    controls) or the CoP velocity ``dz_k = D ĉ_k + E z_{k+1}`` (CoP-position control)."""

    A: np.ndarray
    B: np.ndarray
    D: np.ndarray
    E: np.ndarray | None = None


def cop_row(w: float) -> np.ndarray:
    """``D`` of (1.11): the CoP ``z = c - ddc / ω²`` of both axes."""
    return two_axes(np.array([[1.0, 0.0, -1.0 / w**2]]))


def jerk_model(T: float, w: float) -> PointMassModel:
    """(1.9)-(1.11)."""
    A, B = jerk_matrices(T)
    return PointMassModel(two_axes(A), two_axes(B), cop_row(w))


def _cop_velocity_axis(T: float, w: float) -> tuple[np.ndarray, np.ndarray]:
    sh, ch = np.sinh(w * T), np.cosh(w * T)
    A = np.array([[1.0, sh / w, (ch - 1.0) / w**2], [0.0, ch, sh / w], [0.0, w * sh, ch]])
    B = np.array([[T - sh / w], [1.0 - ch], [-w * sh]])
    return A, B


def cop_velocity_model(T: float, w: float) -> PointMassModel:
    """(1.14)-(1.16)."""
    A, B = _cop_velocity_axis(T, w)
    return PointMassModel(two_axes(A), two_axes(B), cop_row(w))


def cop_position_axis(T: float, w: float, interval: float | None = None):
    """One axis of (1.21)-(1.24): ``A, B (3x1), D (1x3), E``.  With ``interval`` (the length
    of the interval, ``T <= interval``): the state after ``T`` of an interval whose CoP
    velocity ``(z_{k+1} - D̃ ĉ_k) / interval`` is constant (1.19), used to sub-sample."""
    Ti = T if interval is None else interval
    At, Bt = _cop_velocity_axis(T, w)
    Dt = np.array([[1.0, 0.0, -1.0 / w**2]])
    return At - Bt @ Dt / Ti, Bt / Ti, -Dt / Ti, 1.0 / Ti


def cop_position_model(T: float, w: float, interval: float | None = None) -> PointMassModel:
    """(1.21)-(1.27): control = the CoP at the end of the interval (see
    :func:`cop_position_axis` for ``interval``)."""
    A, B, D, E = cop_position_axis(T, w, interval)
    return PointMassModel(two_axes(A), two_axes(B), two_axes(D), E * _I2)


def force_response(tau: float, w: float) -> np.ndarray:
    """What a constant horizontal force ``f`` adds to one axis ``(c, dc, ddc)`` of the point
    mass whose CoP ``z(t)`` is controlled, per unit ``a = f / m`` (m/s²), ``tau`` s after it
    starts.  With the force, ``ddc = ω² (c - z) + a``; the dynamics are linear, so the effect
    is the response from rest of ``δ'' = ω² δ + a``: ``δ(τ) = a (ch(ωτ) - 1) / ω²``,
    ``δ'(τ) = a sh(ωτ) / ω``.  The state's acceleration is the part the CoP makes,
    ``ω² (c - z)``, so that ``z = c - ddc / ω²`` (1.11) still holds: it grows by ``ω² δ``.
    Per unit ``a``: ``[(ch - 1) / ω², sh / ω, ch - 1]``."""
    sh, ch = np.sinh(w * tau), np.cosh(w * tau)
    return np.array([(ch - 1.0) / w**2, sh / w, ch - 1.0])
