"""The triple integrator (manual 3.2) against symbolic derivations done as the manual's Maxima
listings 3.2-3.4 do them, against the printed formulas (typos pinned), and by rollouts."""

import numpy as np
import pytest
import sympy as sp

from humoto_cli.mpc.triple_integrator import triple_integrator, velocity_and_relative_position

T, Ts = sp.symbols("T_k T_s", positive=True)
x0, dx0, ddx0, dddx0, x1, dx1, ddx1 = sp.symbols("x0 dx0 ddx0 dddx0 x1 dx1 ddx1")
X0 = sp.Matrix([x0, dx0, ddx0])
X1 = sp.Matrix([x1, dx1, ddx1])
A = sp.Matrix([[1, T, T**2 / 2], [0, 1, T], [0, 0, 1]])
B = sp.Matrix([T**3 / 6, T**2 / 2, T])
As = A.subs(T, Ts)
Bs = B.subs(T, Ts)
POINTS = [(0.1, 0.0), (0.1, 0.03), (0.1, 0.1), (0.05, 0.021), (0.7, 0.35), (0.7, 0.7)]


def derive(component: int, u):
    """Listing 3.2-3.4: the jerk that reaches X1[component], substituted back."""
    jerk = sp.solve(sp.Eq((A * X0 + B * dddx0)[component], X1[component]), dddx0)[0]
    e, es = A * X0 + B * jerk, As * X0 + Bs * jerk
    return {"A": e.jacobian(X0), "B": e.jacobian([u]), "D": sp.Matrix([jerk]).jacobian(X0),
            "E": sp.Matrix([jerk]).jacobian([u]), "As": es.jacobian(X0), "Bs": es.jacobian([u])}


DERIVED = {"acceleration": derive(2, ddx1), "velocity": derive(1, dx1), "position": derive(0, x1),
           "jerk": {"A": A, "B": B, "D": sp.zeros(1, 3), "E": sp.ones(1, 1), "As": As, "Bs": Bs}}


def num(M: sp.Matrix, t: float, ts: float) -> np.ndarray:
    return np.array(M.subs({T: t, Ts: ts}).evalf(), dtype=float)


@pytest.mark.parametrize("control", DERIVED)
@pytest.mark.parametrize("t,ts", POINTS)
def test_matrices_equal_the_symbolic_derivation(control, t, ts):
    m = triple_integrator(t, control, ts)
    for name, M in DERIVED[control].items():
        np.testing.assert_allclose(getattr(m, name), num(M, t, ts), rtol=1e-13, atol=1e-13, err_msg=name)


@pytest.mark.parametrize("control", DERIVED)
def test_subsampling_at_the_full_interval_is_the_plain_model(control):
    d = DERIVED[control]
    assert sp.simplify(d["As"].subs(Ts, T) - d["A"]) == sp.zeros(3, 3)
    assert sp.simplify(d["Bs"].subs(Ts, T) - d["B"]) == sp.zeros(3, 1)
    m = triple_integrator(0.13, control)
    np.testing.assert_array_equal(m.As, m.A)
    np.testing.assert_array_equal(m.Bs, m.B)


# the manual's printed formulas (3.17), (3.18), (3.21), (3.22), (3.25), (3.26)
PRINTED = {
    "acceleration": dict(
        A=sp.Matrix([[1, T, T**2 / 3], [0, 1, T / 2], [0, 0, 0]]), B=sp.Matrix([T**2 / 6, T / 2, 1]),
        D=sp.Matrix([[0, 0, -1 / T]]), E=sp.Matrix([[1 / T]]),
        As=sp.Matrix([[1, Ts, -(Ts**3 - 3 * T * Ts**2) / (6 * T)], [0, 1, -(Ts**2 - 2 * T * Ts) / (2 * T)], [0, 0, -(Ts - T) / T]]),
        Bs=sp.Matrix([Ts**3 / (6 * T), Ts**2 / (2 * T), Ts / T])),
    "velocity": dict(
        A=sp.Matrix([[1, 2 * T / 3, T**2 / 6], [0, 0, 0], [0, -2 / T, -1]]), B=sp.Matrix([T / 3, 1, 2 / T]),
        D=sp.Matrix([[0, -2 / T**2, -2 / T]]), E=sp.Matrix([[2 / T**2]]),
        As=sp.Matrix([[1, -(Ts**3 - 3 * T**2 * Ts) / (3 * T**2), -(2 * Ts**3 - 3 * T * Ts**2) / (6 * T)],
                      [0, -(Ts**2 - T**2) / T**2, -(Ts**2 - T * Ts) / T], [0, -2 * Ts / T**2, -(2 * Ts - T) / T]]),
        Bs=sp.Matrix([Ts**3 / (3 * T**2), Ts**2 / T**2, 2 * Ts / T**2])),
    "position": dict(
        A=sp.Matrix([[0, 0, 0], [-3 / T, -2, -T / 2], [-6 / T**2, -6 / T, -2]]), B=sp.Matrix([1, 3 / T, 6 / T**2]),
        D=sp.Matrix([[-6 / T**3, -6 / T**2, -3 / T]]), E=sp.Matrix([[6 / T**3]]),
        As=sp.Matrix([[-(Ts**3 - T**3) / T**3, -(Ts**3 - T**2 * Ts) / T**2, -(Ts**3 - T * Ts**2) / (2 * T)],
                      [-3 * Ts**2 / T**3, -(3 * Ts**2 - T**2) / T**2, -(3 * Ts**2 - 2 * T * Ts) / (2 * T)],
                      [-6 * Ts / T**3, -6 * Ts / T**2, -(3 * Ts - T) / T**2]]),  # (3, 3) as printed
        Bs=sp.Matrix([Ts**3 / T**3, 3 * Ts**2 / T**3, 6 * Ts / T**3])),
}


@pytest.mark.parametrize("control", PRINTED)
def test_printed_formulas_agree_except_the_known_typo(control):
    for name, printed in PRINTED[control].items():
        diff = sp.Matrix(sp.simplify(printed - DERIVED[control][name]))
        if control == "position" and name == "As":
            # (3.26): entry (3, 3) is printed -(3 T_s - T_k)/T_k^2; the derivation gives /T_k
            assert sp.simplify(diff[2, 2] - (-(3 * Ts - T) / T**2 + (3 * Ts - T) / T)) == 0
            assert sp.simplify(DERIVED[control][name][2, 2] + (3 * Ts - T) / T) == 0
            diff[2, 2] = 0
        assert diff == sp.zeros(*diff.shape), (control, name, diff)


def jerk_rollout(seed: int = 0, steps: int = 25):
    rng = np.random.default_rng(seed)
    Tk = rng.uniform(0.02, 0.3, steps)
    jerks = rng.normal(0, 5, steps)
    x = [rng.normal(0, 1, 3)]
    for t, j in zip(Tk, jerks):
        m = triple_integrator(t)
        x.append(m.A @ x[-1] + m.B[:, 0] * j)
    return rng, Tk, jerks, np.array(x)


@pytest.mark.parametrize("control,comp", [("acceleration", 2), ("velocity", 1), ("position", 0)])
def test_four_controls_produce_the_same_motion(control, comp):
    """A random jerk sequence with varying T_k, and the accelerations, velocities and
    positions it generates used as controls: each interval gives the same next state, the
    same jerk and the same sub-sampled state as the jerk model."""
    rng, Tk, jerks, x = jerk_rollout()
    for k, t in enumerate(Tk):
        ts = rng.uniform(0, t)
        m = triple_integrator(t, control, ts)
        u = x[k + 1, comp]
        scale = 1e-13 * m.E[0, 0] * (1 + np.max(np.abs(x)))  # E = 1/B_c amplifies rounding
        np.testing.assert_allclose(m.A @ x[k] + m.B[:, 0] * u, x[k + 1], rtol=1e-12, atol=scale)
        np.testing.assert_allclose(m.D @ x[k] + m.E[:, 0] * u, [jerks[k]], rtol=1e-12, atol=scale)
        sub = triple_integrator(ts)  # the jerk model over ts from the same state
        np.testing.assert_allclose(m.As @ x[k] + m.Bs[:, 0] * u, sub.A @ x[k] + sub.B[:, 0] * jerks[k], rtol=1e-12, atol=scale)


@pytest.mark.parametrize("control,comp", [("acceleration", 2), ("velocity", 1)])
def test_stable_controls_reproduce_a_whole_rollout(control, comp):
    _, Tk, _, x = jerk_rollout()
    state = x[0]
    for k, t in enumerate(Tk):
        m = triple_integrator(t, control)
        state = m.A @ state + m.B[:, 0] * x[k + 1, comp]
    np.testing.assert_allclose(state, x[-1], rtol=1e-9, atol=1e-9)


def test_position_control_is_unstable_in_open_loop():
    """Why a long open-loop rollout of the position-controlled model drifts: its
    velocity/acceleration block has the eigenvalues -2 -+ sqrt(3) at every T (a numerical
    property the manual alludes to in 3.2, not an error)."""
    for t in (0.01, 0.1, 1.0):
        ev = np.sort(np.linalg.eigvals(triple_integrator(t, "position").A[1:, 1:]).real)
        np.testing.assert_allclose(ev, [-2 - np.sqrt(3), -2 + np.sqrt(3)], rtol=1e-12)


def test_relative_position_model_against_its_derivation():
    """Part III 1.8 (Pepper: base by velocity, body by position relative to the base),
    derived as listing 1.3 does, and the typos of (1.117) / (1.124)."""
    xs, dxs, ddxs, xd, dxd, ddxd, dxsp, xdp, js, jd = sp.symbols("xs dxs ddxs xd dxd ddxd dxsp xdp js jd")
    Xs, Xd = sp.Matrix([xs, dxs, ddxs]), sp.Matrix([xd, dxd, ddxd])
    jerk_s = sp.solve(sp.Eq((A * Xs + B * js)[1], dxsp), js)[0]
    next_s = A * Xs + B * jerk_s
    jerk_d = sp.solve(sp.Eq((A * Xd + B * jd)[0], next_s[0] + xdp), jd)[0]  # x_{d,k+1} = x_{s,k+1} + u2
    nxt = sp.Matrix.vstack(next_s, A * Xd + B * jerk_d)
    state, u = list(Xs) + list(Xd), [dxsp, xdp]
    derived = {"A": nxt.jacobian(state), "B": nxt.jacobian(u), "D": sp.Matrix([jerk_s, jerk_d]).jacobian(state),
               "E": sp.Matrix([jerk_s, jerk_d]).jacobian(u)}
    for t in (0.1, 0.037):
        m = velocity_and_relative_position(t)
        for name, M in derived.items():
            np.testing.assert_allclose(getattr(m, name), np.array(M.subs(T, t), dtype=float), rtol=1e-13, atol=1e-12)
    Bd = derived["B"]
    assert sp.simplify(Bd - sp.Matrix([[T / 3, 0], [1, 0], [2 / T, 0], [T / 3, 1], [1, 3 / T], [2 / T, 6 / T**2]])) == sp.zeros(6, 2)
    printed_1124 = sp.Matrix([[T / 3, 0], [sp.Rational(1, 3), 0], [sp.Rational(1, 2), 0], [T / 3, 1], [1, 3 / T], [2 / T, 6 / T**2]])
    assert sp.simplify(printed_1124 - Bd)[1:3, 0] != sp.zeros(2, 1)  # (1.124) rows 2-3 are wrong
    # sub-sampling of the composite: at Ts = T it is the plain model
    m = velocity_and_relative_position(0.1, 0.1)
    np.testing.assert_array_equal(m.As, m.A)


def test_bad_arguments():
    with pytest.raises(ValueError):
        triple_integrator(0.1, "snap")
    with pytest.raises(ValueError):
        triple_integrator(0.1, "jerk", 0.2)
    with pytest.raises(ValueError):
        triple_integrator(0.0)
