"""Kronecker and block Kronecker products (manual 3.27-3.30).

``block_kron(A, B, (p, q))`` is ``A ⊠ B`` (3.28): ``B`` is partitioned into blocks of
``p x q`` and block ``(i, j)`` of the result is ``A ⊗ B[i, j]``.  With ``A = I`` this is how a
system that is ``I ⊗ Ā`` (the same dynamics on every axis) is condensed once, for ``Ā``
(3.31-3.32), instead of for the whole state.
"""

from __future__ import annotations

import numpy as np


def kron(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The Kronecker product (3.27)."""
    return np.kron(A, B)


def block_kron(A: np.ndarray, B: np.ndarray, block: tuple[int, int]) -> np.ndarray:
    """``A ⊠ B`` (3.28) for a uniform partition of ``B`` into ``block = (p, q)`` blocks."""
    p, q = block
    rows, cols = B.shape
    if rows % p or cols % q:
        raise ValueError(f"B of shape {B.shape} is not made of {p}x{q} blocks")
    n, m = A.shape
    # blocks[i, :, j, :] = B[i*p:(i+1)*p, j*q:(j+1)*q];  result block (i, j) = kron(A, that block),
    # laid out as (I, n, p, J, m, q) by one broadcast product (cheaper than einsum at these sizes)
    blocks = B.reshape(rows // p, p, cols // q, q)
    out = A[None, :, None, None, :, None] * blocks[:, None, :, :, None, :]
    return out.reshape(rows // p * n * p, cols // q * m * q)


def block_diag(blocks) -> np.ndarray:
    """``diag_k(M_k)`` (1.2) of equally shaped blocks, without a Python loop over rows."""
    blocks = np.asarray(blocks, dtype=float)
    N, p, q = blocks.shape
    out = np.zeros((N, p, N, q))
    out[np.arange(N), :, np.arange(N), :] = blocks
    return out.reshape(N * p, N * q)
