"""Point-mass models (manual Part II 1.1) against the symbolic exact discretisation of
listings 1.1-1.2 (matrix exponential and its integral), against scipy's expm, and against the
ZMP relation in rollouts."""

import numpy as np
import pytest
import scipy.linalg
import sympy as sp

from humoto_cli.families.walking.point_mass import (I_A, I_P, I_PV, I_V, cop_position_model, cop_row, cop_velocity_model,
                                          jerk_model, omega)

w, T, t = sp.symbols("omega T t", positive=True)
Ac = sp.Matrix([[0, 1, 0], [0, 0, 1], [0, w**2, 0]])  # dddc = w^2 (dc - dz)
Bc = sp.Matrix([0, 0, -w**2])
Ad = sp.simplify((Ac * T).exp().applyfunc(lambda e: e.rewrite(sp.cosh)))
Bd = sp.simplify(sp.integrate((Ac * t).exp(), (t, 0, T)) * Bc)
Dt = sp.Matrix([[1, 0, -1 / w**2]])
POSITION = {"A": Ad - Bd * Dt / T, "B": Bd / T, "D": -Dt / T}
POINTS = [(0.1, 3.47), (0.1, omega(0.75)), (0.03, 2.0), (0.7, 5.0)]
I2 = np.eye(2)


def num(M, tk, wk):
    return np.kron(I2, np.array(sp.Matrix(M).subs({T: tk, w: wk}).evalf(), dtype=float))


@pytest.mark.parametrize("tk,wk", POINTS)
def test_cop_velocity_model_is_the_exact_discretisation(tk, wk):
    m = cop_velocity_model(tk, wk)
    np.testing.assert_allclose(m.A, num(Ad, tk, wk), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(m.B, num(Bd, tk, wk), rtol=1e-12, atol=1e-12)
    # independently: the augmented-matrix exponential gives both A and B
    M = np.zeros((4, 4))
    M[:3, :3] = np.array([[0, 1, 0], [0, 0, 1], [0, wk**2, 0]])
    M[:3, 3] = [0, 0, -wk**2]
    E = scipy.linalg.expm(M * tk)
    np.testing.assert_allclose(m.A[:3, :3], E[:3, :3], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(m.B[:3, 0], E[:3, 3], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("tk,wk", POINTS)
def test_cop_position_model_equals_its_derivation(tk, wk):
    m = cop_position_model(tk, wk)
    for name, M in POSITION.items():
        np.testing.assert_allclose(getattr(m, name), num(M, tk, wk), rtol=1e-12, atol=1e-12, err_msg=name)
    np.testing.assert_allclose(m.E, I2 / tk)


def test_printed_1_25_entries_and_its_typos():
    """(1.25) with sh, ch: the x block agrees with the derivation; the y block's last entry is
    printed with w^2 T where the derivation (and the x block) has w T."""
    sh, ch = sp.sinh(w * T), sp.cosh(w * T)
    printed_x = sp.Matrix([[sh / (w * T), sh / w, -(sh - w * T * ch) / (w**3 * T)],
                           [(ch - 1) / T, ch, (w * T * sh - ch + 1) / (w**2 * T)],
                           [w * sh / T, w * sh, -(sh - w * T * ch) / (w * T)]])
    printed_y_last = -(sh - w * T * ch) / (w**2 * T)
    for tk, wk in POINTS:
        at = {T: tk, w: wk}
        derived = np.array(POSITION["A"].subs(at).evalf(), dtype=float)
        np.testing.assert_allclose(np.array(printed_x.subs(at).evalf(), dtype=float), derived, rtol=1e-12, atol=1e-12)
        assert abs(float(printed_y_last.subs(at)) - derived[2, 2]) > 1e-3 * abs(derived[2, 2])


@pytest.mark.parametrize("tk,wk", POINTS)
def test_jerk_model(tk, wk):
    m = jerk_model(tk, wk)
    A = np.array([[1, tk, tk**2 / 2], [0, 1, tk], [0, 0, 1]])
    np.testing.assert_allclose(m.A, np.kron(I2, A))
    np.testing.assert_allclose(m.B[:, 0], [tk**3 / 6, tk**2 / 2, tk, 0, 0, 0])  # (1.10): T_k, not T
    np.testing.assert_allclose(m.D, [[1, 0, -1 / wk**2, 0, 0, 0], [0, 0, 0, 1, 0, -1 / wk**2]])


def test_cop_position_and_cop_velocity_models_give_the_same_motion():
    """Per interval T_k, omega_k: a random CoP-velocity sequence rolled out with the CoP-velocity
    model, and the CoP positions it reaches used as controls of the CoP-position model."""
    rng = np.random.default_rng(1)
    c = rng.normal(0, 0.1, 6)
    c_pos = c.copy()
    for _ in range(30):
        tk, wk = rng.uniform(0.05, 0.2), omega(rng.uniform(0.7, 0.9))
        dz = rng.normal(0, 0.3, 2)
        vel = cop_velocity_model(tk, wk)
        c = vel.A @ c + vel.B @ dz
        z_next = vel.D @ c  # (1.14): z_{k+1} = D c_{k+1}
        pos = cop_position_model(tk, wk)
        np.testing.assert_allclose(pos.D @ c_pos + pos.E @ z_next, dz, rtol=1e-9, atol=1e-10)  # (1.22)
        c_pos = pos.A @ c_pos + pos.B @ z_next
        np.testing.assert_allclose(c_pos, c, rtol=1e-9, atol=1e-11)
        np.testing.assert_allclose(cop_row(wk) @ c_pos, z_next, atol=1e-11)


def test_selection_matrices():
    c = np.arange(1.0, 7.0)  # (x, dx, ddx, y, dy, ddy)
    np.testing.assert_array_equal(I_P @ c, [1, 4])
    np.testing.assert_array_equal(I_V @ c, [2, 5])  # (1.4) prints this row with five entries
    np.testing.assert_array_equal(I_A @ c, [3, 6])
    np.testing.assert_array_equal(I_PV @ c, [1, 2, 4, 5])


def test_omega():
    assert omega(0.814) == pytest.approx(np.sqrt(9.8 / 0.814))
