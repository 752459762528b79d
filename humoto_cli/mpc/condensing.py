"""Condensing of linear MPC models (manual 3.1).

Model (3.1)-(3.2), for intervals ``k = 0 .. N-1``::

    x_{k+1} = A_k x_k + B_k u_k          y_{k+1} = D_k x_k + E_k u_k

Condensing gives ``v_x = U_x x_0 + U_u v_u`` (3.3) and ``v_y = O_x x_0 + O_u v_u`` (3.5) with
``v_x = (x_1 .. x_N)``, ``v_y = (y_1 .. y_N)``, ``v_u = (u_0 .. u_{N-1})`` (3.4).  Three cases
(3.1.1): time-variant (3.7)-(3.8), varying in the first interval only (3.9)-(3.10),
time-invariant (3.11)-(3.12).  Loops run over the ``N`` intervals only (each step one matrix
product of a whole block row); the time-invariant cases place the blocks ``A^(k-j) B`` with
index arithmetic.

For a system that is ``I ⊗ Ā`` on several identical axes (the x and y axes of a point mass),
:func:`condense_axes` condenses ``Ā`` once and returns ``I ⊠ Ū`` (3.29)-(3.32).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .kronecker import block_kron


def condense(A: Sequence[np.ndarray], B: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """``U_x, U_u`` of a time-variant system (3.7): ``A[k], B[k]`` for ``k = 0 .. N-1``."""
    N = len(A)
    n, m = B[0].shape
    Ux = np.empty((N, n, n))
    Uu = np.zeros((N, n, N, m))
    Ux[0] = A[0]
    Uu[0, :, 0] = B[0]
    for k in range(1, N):  # x_{k+1} = A_k x_k + B_k u_k, applied to a whole block row
        Ux[k] = A[k] @ Ux[k - 1]
        Uu[k, :, :k] = np.einsum("ab,bjc->ajc", A[k], Uu[k - 1, :, :k])
        Uu[k, :, k] = B[k]
    return Ux.reshape(N * n, n), Uu.reshape(N * n, N * m)


def _powers(A: np.ndarray, N: int) -> np.ndarray:
    """``A^0 .. A^N`` stacked, shape ``(N + 1, n, n)``."""
    P = np.empty((N + 1,) + A.shape)
    P[0] = np.eye(A.shape[0])
    for k in range(1, N + 1):
        P[k] = P[k - 1] @ A
    return P


def _toeplitz_blocks(PB: np.ndarray, N: int) -> np.ndarray:
    """Lower block-triangular ``[k, j] = PB[k - j]`` for ``k >= j`` (zero above)."""
    _, n, m = PB.shape
    lag = np.arange(N)[:, None] - np.arange(N)[None, :]
    blocks = PB[np.clip(lag, 0, None)] * (lag >= 0)[:, :, None, None]  # (N, N, n, m)
    return blocks.transpose(0, 2, 1, 3).reshape(N * n, N * m)


def condense_time_invariant(A: np.ndarray, B: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray]:
    """``U_x, U_u`` of a time-invariant system (3.11)."""
    P = _powers(A, N)
    return P[1:].reshape(N * A.shape[0], A.shape[0]), _toeplitz_blocks(P[:N] @ B, N)


def condense_first_varying(A0: np.ndarray, B0: np.ndarray, A: np.ndarray, B: np.ndarray,
                           N: int) -> tuple[np.ndarray, np.ndarray]:
    """``U_x, U_u`` of a system that differs only in its first interval (3.9): ``A0, B0`` for
    ``k = 0`` (e.g. the remainder of the current interval), ``A, B`` afterwards."""
    n, m = B.shape
    P = _powers(A, N - 1)
    Ux = (P @ A0).reshape(N * n, n)
    Uu = _toeplitz_blocks(P @ B, N)
    Uu[:, :m] = (P @ B0).reshape(N * n, m)
    return Ux, Uu


def condense_output(D: Sequence[np.ndarray], E: Sequence[np.ndarray], Ux: np.ndarray,
                    Uu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``O_x, O_u`` (3.6) of the outputs ``y_{k+1} = D_k x_k + E_k u_k``: ``x_0`` for
    ``k = 0`` and the condensed ``x_k`` after."""
    D, E = np.asarray(D, dtype=float), np.asarray(E, dtype=float)
    N, p, n = D.shape
    m = E.shape[2]
    x_prev = np.concatenate([np.eye(n)[None], Ux.reshape(N, n, n)[:-1]])  # coefficients of x_k in x_0
    u_prev = np.concatenate([np.zeros((1, n, N * m)), Uu.reshape(N, n, N * m)[:-1]])
    Ox = np.einsum("kpn,knj->kpj", D, x_prev).reshape(N * p, n)
    Ou = np.einsum("kpn,knj->kpj", D, u_prev).reshape(N, p, N, m)
    Ou[np.arange(N), :, np.arange(N), :] += E
    return Ox, Ou.reshape(N * p, N * m)


def condense_axes(Ux_bar: np.ndarray, Uu_bar: np.ndarray, axes: int, state: int,
                  control: int) -> tuple[np.ndarray, np.ndarray]:
    """``I ⊠ Ū_x, I ⊠ Ū_u`` (3.31)-(3.32): the condensed matrices of ``I_axes ⊗ Ā`` from
    those of ``Ā`` (``state x state``, control width ``control``).  The states of
    ``v_x`` are then ordered per interval, axis-major inside: ``(x^x_k, x^y_k)``."""
    I = np.eye(axes)
    return block_kron(I, Ux_bar, (state, state)), block_kron(I, Uu_bar, (state, control))
