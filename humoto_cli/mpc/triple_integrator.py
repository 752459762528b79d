"""The discrete-time triple integrator (manual 3.2), controlled by the jerk or by the
acceleration, velocity or position of the next state, with sub-sampling.

State ``x_k = (x, dx, ddx)`` at the start of interval ``k`` of length ``T`` (seconds).
Jerk control (3.13-3.14): ``x_{k+1} = A x_k + B dddx_k``.

Control by component ``c`` of the next state (``c = 2`` acceleration (3.15-3.18), ``1``
velocity (3.19-3.22), ``0`` position (3.23-3.26)), as the manual's Maxima listings derive it:
the jerk that reaches ``u = (x_{k+1})_c`` is ``dddx_k = D x_k + E u`` with
``D = -A[c] / B[c]`` and ``E = 1 / B[c]``; substituted back, ``x_{k+1} = (A + B D) x_k + B E u``.
Sub-sampling at ``T_s in [0, T]`` keeps that jerk and integrates it for ``T_s`` only:
``x(t_k + T_s) = (A(T_s) + B(T_s) D) x_k + B(T_s) E u``; at ``T_s = T`` this is the plain model.

``D, E`` are the output matrices of the jerk: they give the piece-wise constant jerk of the
interval (and so its acceleration, velocity and position at any instant).

Manual typo: in (3.26) the entry (3, 3) of ``A_s`` is printed ``-(3 T_s - T_k) / T_k^2``; the
derivation gives ``1 + T_s * (-3 / T_k) = -(3 T_s - T_k) / T_k`` (an acceleration-to-
acceleration entry must be dimensionless).  The code follows the derivation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

POSITION, VELOCITY, ACCELERATION = 0, 1, 2
CONTROLS = {"jerk": None, "acceleration": ACCELERATION, "velocity": VELOCITY, "position": POSITION}


def jerk_matrices(T: float) -> tuple[np.ndarray, np.ndarray]:
    """``A, B`` of (3.14) for an interval of length ``T``."""
    A = np.array([[1.0, T, T * T / 2], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    B = np.array([[T**3 / 6], [T * T / 2], [T]])
    return A, B


def acceleration_response(tau: float) -> np.ndarray:
    """What a constant extra acceleration of 1 m/s² (an external force over the mass), acting
    from rest for ``tau`` s, adds to ``(x, dx, ddx)``: ``[tau²/2, tau, 0]``.  The state's
    acceleration is the one the jerk integrates (the actuated part); the force's comes on top."""
    return np.array([tau * tau / 2, tau, 0.0])


def integrate_jerk(states: np.ndarray, jerk: np.ndarray, t: float) -> np.ndarray:
    """States ``(K, 3)`` (position, velocity, acceleration of ``K`` integrators) after ``t``
    seconds of the constant jerks ``(K,)``: ``x A(t)ᵀ + j B(t)ᵀ`` with ``A, B`` of (3.14)."""
    A, B = jerk_matrices(t)
    return states @ A.T + np.outer(jerk, B[:, 0])


@dataclass(frozen=True)
class TripleIntegrator:
    """One interval of a triple integrator under a given control.

    ``A, B``: ``x_{k+1} = A x_k + B u_k``;  ``D, E``: the jerk ``dddx_k = D x_k + E u_k``;
    ``As, Bs``: the state at ``t_k + T_s``: ``As x_k + Bs u_k``."""

    A: np.ndarray
    B: np.ndarray
    D: np.ndarray
    E: np.ndarray
    As: np.ndarray
    Bs: np.ndarray


def from_jerk_law(D: np.ndarray, E: np.ndarray, T: float, Ts: float) -> TripleIntegrator:
    """The model of ``q`` stacked triple integrators whose jerks are ``D x_k + E u_k`` on the
    interval: ``x(t_k + t) = A_j(t) x_k + B_j(t) (D x_k + E u_k)`` at ``t = T`` and ``t = Ts``
    (``A_j, B_j`` of (3.14), block-diagonal over the ``q`` integrators)."""
    q = D.shape[0]
    Aj, Bj = (np.kron(np.eye(q), M) for M in jerk_matrices(T))
    Ajs, Bjs = (np.kron(np.eye(q), M) for M in jerk_matrices(Ts))
    return TripleIntegrator(Aj + Bj @ D, Bj @ E, D, E, Ajs + Bjs @ D, Bjs @ E)


def _check(T: float, Ts: float | None) -> float:
    if not T > 0:
        raise ValueError(f"T must be > 0, got {T}")
    Ts = T if Ts is None else Ts
    if not 0 <= Ts <= T:
        raise ValueError(f"Ts must be in [0, T], got Ts = {Ts}, T = {T}")
    return Ts


def triple_integrator(T: float, control: str = "jerk", Ts: float | None = None) -> TripleIntegrator:
    """The matrices of an interval of length ``T`` (s) under ``control`` in
    ``jerk | acceleration | velocity | position`` (of the next state), sub-sampled at ``Ts``
    (default ``T``)."""
    if control not in CONTROLS:
        raise ValueError(f"unknown control {control!r} (choose from {', '.join(CONTROLS)})")
    Ts = _check(T, Ts)
    c = CONTROLS[control]
    if c is None:
        return from_jerk_law(np.zeros((1, 3)), np.ones((1, 1)), T, Ts)
    A, B = jerk_matrices(T)
    return from_jerk_law(-A[c:c + 1] / B[c, 0], np.array([[1.0 / B[c, 0]]]), T, Ts)


def velocity_and_relative_position(T: float, Ts: float | None = None) -> TripleIntegrator:
    """Two triple integrators ``(s, d)`` (state ``(x_s, dx_s, ddx_s, x_d, dx_d, ddx_d)``):
    ``s`` controlled by its next velocity, ``d`` by its next position *relative to*
    ``s``'s next position, ``u = (dx_{s,k+1}, x_{d,k+1} - x_{s,k+1})`` (manual Part III 1.8,
    Pepper's base and body: (1.112)-(1.118), (1.119)-(1.126)).  ``D, E`` give the two jerks.

    Manual typos settled by this derivation (``x_{d,k+1} = x_{s,k+1} + u_2`` with
    ``x_{s,k+1} = [1, 2T/3, T^2/6] x_s + T/3 u_1``, substituted into the position-controlled
    ``d``): ``B`` is ``[[T/3, 0], [1, 0], [2/T, 0], [T/3, 1], [1, 3/T], [2/T, 6/T^2]]``;
    (1.117) prints a garbled seventh row and (1.124) prints rows 2-3 as ``1/3, 1/2``."""
    Ts = _check(T, Ts)
    s, d = triple_integrator(T, "velocity"), triple_integrator(T, "position")
    next_pos_s = np.hstack([s.A[0], np.zeros(3)]), np.array([s.B[0, 0], 0.0])  # x_{s,k+1} = r x + b u
    D = np.zeros((2, 6))
    E = np.zeros((2, 2))
    D[0, :3], E[0, 0] = s.D[0], s.E[0, 0]
    D[1, 3:] = d.D[0]
    D[1] += d.E[0, 0] * next_pos_s[0]
    E[1] = d.E[0, 0] * (next_pos_s[1] + np.array([0.0, 1.0]))
    return from_jerk_law(D, E, T, Ts)
