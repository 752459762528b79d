"""Condensing (manual 3.1) against direct step-by-step rollouts of random systems, and the
block Kronecker identities (3.29)-(3.32)."""

import numpy as np
import pytest

from humoto_cli.families.walking.point_mass import cop_position_model, omega
from humoto_cli.mpc.condensing import (condense, condense_axes, condense_first_varying, condense_output,
                                       condense_time_invariant)
from humoto_cli.mpc.kronecker import block_diag, block_kron, kron
from humoto_cli.mpc.triple_integrator import triple_integrator

rng = np.random.default_rng(7)


def rollout(A, B, D, E, x0, u):
    xs, ys, x = [], [], x0
    for k in range(len(A)):
        ys.append(D[k] @ x + E[k] @ u[k])  # (3.2): y_{k+1} from x_k, u_k
        x = A[k] @ x + B[k] @ u[k]
        xs.append(x)
    return np.concatenate(xs), np.concatenate(ys)


def random_system(N, n=4, m=2, p=3, case="variant"):
    def mats():
        return rng.normal(0, 0.6, (n, n)), rng.normal(0, 1, (n, m)), rng.normal(0, 1, (p, n)), rng.normal(0, 1, (p, m))

    if case == "variant":
        return [list(z) for z in zip(*[mats() for _ in range(N)])]
    first, rest = mats(), mats()
    if case == "first":
        return [[first[i]] + [rest[i]] * (N - 1) for i in range(4)]
    return [[rest[i]] * N for i in range(4)]


@pytest.mark.parametrize("N", [1, 2, 7, 16])
@pytest.mark.parametrize("case", ["variant", "first", "invariant"])
def test_condensed_matrices_equal_a_rollout(case, N):
    A, B, D, E = random_system(N, case=case)
    if case == "variant":
        Ux, Uu = condense(A, B)
    elif case == "first":
        Ux, Uu = condense_first_varying(A[0], B[0], A[-1], B[-1], N)
    else:
        Ux, Uu = condense_time_invariant(A[0], B[0], N)
    Ox, Ou = condense_output(D, E, Ux, Uu)
    for _ in range(3):
        x0, u = rng.normal(0, 1, 4), rng.normal(0, 1, (N, 2))
        vx, vy = rollout(A, B, D, E, x0, u)
        np.testing.assert_allclose(Ux @ x0 + Uu @ u.ravel(), vx, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(Ox @ x0 + Ou @ u.ravel(), vy, rtol=1e-12, atol=1e-12)
    # all three constructions agree where they apply
    Ux2, Uu2 = condense(A, B)
    np.testing.assert_allclose(Ux, Ux2, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(Uu, Uu2, rtol=1e-12, atol=1e-13)


def test_block_kronecker_identities():
    I = np.eye(2)
    Ab, Bb = rng.normal(0, 1, (6, 9)), rng.normal(0, 1, (9, 4))  # blocks 3x3 and 3x2
    # (3.29): (I ⊠ A)(I ⊠ B) = I ⊠ (AB)
    np.testing.assert_allclose(block_kron(I, Ab, (3, 3)) @ block_kron(I, Bb, (3, 2)), block_kron(I, Ab @ Bb, (3, 2)), atol=1e-12)
    # (3.30): diag_k(I ⊗ A_k) = I ⊠ diag_k(A_k)
    Ak = rng.normal(0, 1, (4, 3, 3))
    np.testing.assert_allclose(block_diag([kron(I, a) for a in Ak]), block_kron(I, block_diag(Ak), (3, 3)))
    # the definition (3.28) block by block
    K = block_kron(I, Ab, (3, 3))
    for i in range(2):
        for j in range(3):
            np.testing.assert_array_equal(K[6 * i:6 * i + 6, 6 * j:6 * j + 6], np.kron(I, Ab[3 * i:3 * i + 3, 3 * j:3 * j + 3]))


@pytest.mark.parametrize("case", ["invariant", "variant"])
def test_axes_are_condensed_once(case):
    """(3.31)-(3.32): condensing one axis of I ⊗ Ā and taking I ⊠ Ū equals condensing the
    whole two-axis system (the x/y axes of a point mass, per-interval T_k)."""
    N = 16
    Tk = np.full(N, 0.1) if case == "invariant" else rng.uniform(0.05, 0.15, N)
    bars = [triple_integrator(t, "velocity") for t in Tk]
    Uxb, Uub = condense([m.A for m in bars], [m.B for m in bars])
    Ux, Uu = condense([np.kron(np.eye(2), m.A) for m in bars], [np.kron(np.eye(2), m.B) for m in bars])
    Uxk, Uuk = condense_axes(Uxb, Uub, axes=2, state=3, control=1)
    np.testing.assert_allclose(Uxk, Ux, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(Uuk, Uu, rtol=1e-13, atol=1e-13)


def test_point_mass_preview_first_interval_varying():
    """The WPG situation: the first interval is the remainder of the current one."""
    N, w = 16, omega(0.814)
    first, rest = cop_position_model(0.04, w), cop_position_model(0.1, w)
    Ux, Uu = condense_first_varying(first.A, first.B, rest.A, rest.B, N)
    A = [first.A] + [rest.A] * (N - 1)
    B = [first.B] + [rest.B] * (N - 1)
    x0, u = rng.normal(0, 0.1, 6), rng.normal(0, 0.05, (N, 2))
    vx, _ = rollout(A, B, [np.zeros((1, 6))] * N, [np.zeros((1, 2))] * N, x0, u)
    np.testing.assert_allclose(Ux @ x0 + Uu @ u.ravel(), vx, rtol=1e-11, atol=1e-12)
