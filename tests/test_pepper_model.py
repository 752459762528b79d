"""Pepper's two-point-mass model (manual Part III ch.1) against independent truth: the moment
balance of two point masses, direct rollouts of four triple integrators, and the meaning of
each version's controls."""

import json
from pathlib import Path

import numpy as np
import pytest

from humoto_cli.mpc.frames import rotations
from humoto_cli.families.pepper.two_point_mass import VERSIONS, Horizon, Limits, TwoPointMass, advance, form_step
from humoto_cli.mpc.triple_integrator import jerk_matrices
from humoto_cli.paths import specs_dir
from humoto_cli.families import load_scenario
from humoto_cli.sim.loop import collect

PEPPER = TwoPointMass(16.34234, 12.3389, 0.125564931735602, 0.75, 9.8)
LIMITS = Limits(0.07 / np.sqrt(2), 0.5 / np.sqrt(2), 1 / np.sqrt(2), np.array([-0.06, -0.03]), np.array([0.06, 0.03]))
DATA = Path(__file__).parent / "data"


def test_cop_offset_is_where_the_moments_of_gravity_and_inertia_vanish():
    """A ground reaction at the CoP balances the moments of gravity and of the inertial
    forces of both masses: Σ (r_i - p) × m_i (g + (-c̈_i)) has no horizontal part.  Solved for
    p by least squares over the 3-D cross products, not by the formula of the model."""
    rng = np.random.default_rng(1)
    g = np.array([0.0, 0.0, -PEPPER.gravity])
    for _ in range(20):
        base, body = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
        masses = [(PEPPER.base_mass, np.array([*base[:, 0], PEPPER.base_height]), np.array([*base[:, 2], 0.0])),
                  (PEPPER.body_mass, np.array([*body[:, 0], PEPPER.body_height]), np.array([*body[:, 2], 0.0]))]

        def moment(p):
            P = np.array([p[0], p[1], 0.0])
            return sum(np.cross(r - P, m * (g - a)) for m, r, a in masses)[:2]

        m0 = moment(np.zeros(2))
        Jac = np.column_stack([moment(e) - m0 for e in np.eye(2)])  # the moment is affine in p
        p = np.linalg.solve(Jac, -m0)
        assert np.allclose(moment(p), 0.0, atol=1e-9)
        assert np.allclose(base[:, 0] + PEPPER.cop_offset(base, body), p, atol=1e-12)


def _random_controls(version, rng, N):
    """Controls of a plausible size (m/s, m or m/s³)."""
    scale = {"basic": 1.0, "v1": 0.3, "v1_sparse": 0.3, "v2": 0.05, "v3": 0.02}[version]
    return scale * rng.normal(size=4 * N)


@pytest.mark.parametrize("version", VERSIONS)
def test_condensed_expressions_equal_a_rollout_and_the_controls_mean_what_they_say(version):
    rng = np.random.default_rng(7)
    N, T = (4 if version == "v2" else 15), 0.1  # v2's body dynamics grow by 3.7 per interval: a short horizon keeps the rollout exact
    thetas = 0.3 + np.cumsum(np.full(N, 0.4 * T))
    horizon = Horizon(T, thetas, np.zeros((N, 2)), np.zeros((N, 2)))
    base, body = 0.1 * rng.normal(size=(2, 3)), 0.1 * rng.normal(size=(2, 3))
    step = form_step(version, PEPPER, horizon, base, body, LIMITS)
    e, chi = step.expressions, _random_controls(version, rng, N)
    assert sum(step.variables.values()) == chi.size
    bj, dj = e["base_jerk"].value(chi).reshape(N, 2), e["body_jerk"].value(chi).reshape(N, 2)
    A, B = jerk_matrices(T)
    b, d = base.copy(), body.copy()
    u = chi.reshape(N, 4) if version != "v1_sparse" else None
    slack = 1e-9 + 1e-15 * max(np.abs(bj).max(), np.abs(dj).max())  # the rollout's rounding, ~ε |jerk|
    for k in range(N):
        b, d = b @ A.T + np.outer(bj[k], B[:, 0]), d @ A.T + np.outer(dj[k], B[:, 0])
        offset = rotations([thetas[k]])[0].T @ (d[:, 0] - b[:, 0])
        truth = {"base_position": b[:, 0], "base_velocity": b[:, 1], "base_acceleration": b[:, 2],
                 "body_position": d[:, 0], "body_velocity": d[:, 1], "body_acceleration": d[:, 2],
                 "cop_offset": PEPPER.cop_offset(b, d), "cop": b[:, 0] + PEPPER.cop_offset(b, d), "body_offset": offset}
        for name, value in truth.items():
            got = e[name].value(chi)[2 * k:2 * k + 2]
            assert np.allclose(got, value, rtol=1e-9, atol=slack), (name, k)
        # the controls of interval k are the quantities the version names (manual order s^x, d^x, s^y, d^y)
        if version == "basic":
            assert np.allclose(u[k, [0, 2]], bj[k]) and np.allclose(u[k, [1, 3]], dj[k])
        elif version == "v1_sparse":
            assert np.allclose(chi[2 * k:2 * k + 2], b[:, 1]) and np.allclose(chi[2 * N + 2 * k:2 * N + 2 * k + 2], dj[k])
        else:
            assert np.allclose(u[k, [0, 2]], b[:, 1], atol=1e-12)
            second = {"v1": dj[k], "v2": offset, "v3": PEPPER.cop_offset(b, d)}[version]
            assert np.allclose(u[k, [1, 3]], second, rtol=1e-9, atol=slack)


def test_v1_sparse_is_v1_with_its_variables_permuted():
    rng = np.random.default_rng(3)
    N = 15
    horizon = Horizon(0.1, np.linspace(0.0, 1.0, N), rng.normal(size=(N, 2)), rng.normal(size=(N, 2)))
    base, body = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    dense, sparse = (form_step(v, PEPPER, horizon, base, body, LIMITS) for v in ("v1", "v1_sparse"))
    # dense per interval (v_s^x, j_d^x, v_s^y, j_d^y); sparse [v_s (2N); j_d (2N)]
    perm = np.concatenate([[4 * k, 4 * k + 2] for k in range(N)] + [[4 * k + 1, 4 * k + 3] for k in range(N)])
    for name in ("base_position", "body_offset", "cop_offset", "base_jerk", "body_acceleration"):
        a, b = dense.expressions[name], sparse.expressions[name]
        assert np.allclose(a.M[:, perm], b.M, atol=1e-10) and np.allclose(a.m, b.m, atol=1e-12)


def test_advance_integrates_constant_jerks():
    rng = np.random.default_rng(5)
    base, body = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    jb, jd = rng.normal(size=2), rng.normal(size=2)
    t = 0.037
    nb, nd = advance(base, body, jb, jd, t)
    for state, j, new in ((base, jb, nb), (body, jd, nd)):
        x, v, a = state[:, 0], state[:, 1], state[:, 2]
        assert np.allclose(new[:, 0], x + v * t + a * t**2 / 2 + j * t**3 / 6)
        assert np.allclose(new[:, 1], v + a * t + j * t**2 / 2)
        assert np.allclose(new[:, 2], a + j * t)


def test_the_original_regression_run_is_reproduced():
    """The original's regression test (circle, Hierarchy00, its base_radius 0.7 and initial
    body height): the last of its 85 MPC solutions, to the original's own 1e-8 (relative)."""
    ref = np.array(json.loads((DATA / "pepper_regression_000.json").read_text())["x"])
    s = load_scenario(specs_dir() / "pepper" / "circle.yaml",
                      ["robot.base.support_radius=0.7", "robot.body.com_height=0.750001340031501"])
    records, status = collect(s, 85)
    assert status.value == "optimal" and len(records) == 85
    x = records[-1].solution.chi
    assert np.linalg.norm(x - ref) <= 1e-8 * np.linalg.norm(ref)
