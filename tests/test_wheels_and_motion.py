"""Wheel velocities (manual Part III ch.2) against the rigid-body motion of the contact
points, the saturation geometry, and the motion plan's references."""

import numpy as np
import pytest

from humoto_cli.mpc.frames import rotations
from humoto_cli.families.pepper.motion_plan import MotionPlan, Segment, arc
from humoto_cli.families.pepper.wheels import Wheel, saturated, wheel_matrix, wheel_speeds

PEPPER_WHEELS = [Wheel((0.09, 0.155), 1.07519348146676, 0.07), Wheel((0.09, -0.155), -1.07519348146676, 0.07),
                 Wheel((-0.17, 0.0), -np.pi, 0.07)]
LIMIT = 6.28319


def test_the_matrix_has_the_rows_of_the_reference_notes():
    T = wheel_matrix(PEPPER_WHEELS)
    expected = [[12.566888, -6.793744, -2.559305], [-12.566888, -6.793744, -2.559305], [0.0, 14.285714, -2.428571]]
    assert np.allclose(T, expected, atol=5e-7)


def test_wheel_speeds_are_the_rolling_speeds_of_the_contact_points():
    """Contact point i of a base moving at (v, ω) from pose (c0, yaw0): c(t) + R(yaw(t)) d_i,
    differentiated numerically; its component along the wheel's rolling direction in the
    world, over the radius."""
    T = wheel_matrix(PEPPER_WHEELS)
    rng = np.random.default_rng(2)
    for _ in range(20):
        yaw0, omega = rng.uniform(-np.pi, np.pi), rng.normal()
        v, c0 = rng.normal(size=2), rng.normal(size=2)

        def contact(i, t):
            return c0 + v * t + rotations([yaw0 + omega * t])[0] @ np.asarray(PEPPER_WHEELS[i].position)

        h = 1e-6
        for i, w in enumerate(PEPPER_WHEELS):
            vel = (contact(i, h) - contact(i, -h)) / (2 * h)
            rolling = rotations([yaw0])[0] @ np.array([np.sin(w.yaw), -np.cos(w.yaw)])
            assert wheel_speeds(T, yaw0, v, omega)[i] == pytest.approx(rolling @ vel / w.radius, abs=1e-6)


def test_forward_motion_saturates_the_front_wheels_where_the_geometry_says():
    T = wheel_matrix(PEPPER_WHEELS)
    # the front wheels roll at |sin θ| v / r: the limit is reached at r·w_max / sin θ
    v_limit = 0.07 * LIMIT / np.sin(1.07519348146676)
    assert v_limit == pytest.approx(0.49998, abs=1e-5)  # just below the nominal 0.5 m/s
    for yaw in (0.0, 0.7):
        ahead = rotations([yaw])[0] @ np.array([1.0, 0.0])
        below = wheel_speeds(T, yaw, (v_limit - 1e-9) * ahead, 0.0)
        above = wheel_speeds(T, yaw, (v_limit + 1e-9) * ahead, 0.0)
        assert saturated(below, LIMIT).tolist() == [False, False, False]
        assert saturated(above, LIMIT).tolist() == [True, True, False]
        assert abs(above[2]) < 1e-12  # the back wheel's axle is along x: it does not roll
    assert saturated(wheel_speeds(T, 0.0, np.array([0.5, 0.0]), 0.0), LIMIT).tolist() == [True, True, False]


def test_arc_is_the_integral_of_the_rotated_velocity():
    rng = np.random.default_rng(4)
    for omega in (0.0, 1e-14, 0.3, -1.7):
        yaw, v, tau = rng.normal(), rng.normal(size=2), 2.3
        s = np.linspace(0.0, tau, 20001)
        f = np.einsum("kij,j->ki", rotations(yaw + omega * s), v)
        numeric = ((f[1:] + f[:-1]) / 2 * np.diff(s)[:, None]).sum(axis=0)
        assert np.allclose(arc(yaw, omega, v, tau), numeric, atol=1e-8)


def test_horizon_references_of_a_motion_plan():
    plan = MotionPlan([Segment(1.0, np.array([0.2, 0.0]), None, 0.5), Segment(0.5, None, np.array([3.0, 1.0]), -1.0)],
                      np.array([1.0, 2.0]), 0.25)
    T, N = 0.1, 15
    thetas, vel, pos, omegas = plan.horizon(0.7, 0.6, N, T)
    # intervals starting before t = 1.0 turn at 0.5 rad/s, the next five at -1, then idle
    assert np.allclose(omegas, [0.5] * 3 + [-1.0] * 5 + [0.0] * 7)
    assert np.allclose(thetas, 0.6 + np.cumsum(omegas * T))
    assert np.allclose(vel[:3], [rotations([th])[0] @ [0.2, 0.0] for th in thetas[:3]]) and np.allclose(vel[3:], 0.0)
    # the commanded path: an arc from the start, then the position target, held afterwards
    assert np.allclose(pos[0], [1.0, 2.0] + arc(0.25, 0.5, np.array([0.2, 0.0]), 0.8))
    assert np.allclose(pos[3:], [3.0, 1.0])
    assert plan.duration == pytest.approx(1.5)
