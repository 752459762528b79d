"""The swing foot cubic (manual 2.7) against its boundary conditions and derivatives."""

import numpy as np
import pytest
import sympy as sp

from humoto_cli.families.walking.swing_foot import Cubic, swing_step


def test_acceleration_and_jerk_are_the_manuals_closed_forms():
    # (2.59) and (2.61) derived again with sympy from the boundary conditions (2.52)-(2.53)
    a, b, t, yi, vi, yf, tf = sp.symbols("a b t y_i v_i y_f t_f")
    y = a * t**3 + b * t**2 + vi * t + yi
    sol = sp.solve([y.subs(t, tf) - yf, sp.diff(y, t).subs(t, tf)], [a, b])
    acc0, jerk0 = sp.simplify(2 * sol[b]), sp.simplify(6 * sol[a])
    assert sp.simplify(acc0 - (6 * (yf - yi) / tf**2 - 4 * vi / tf)) == 0
    assert sp.simplify(jerk0 - (-12 * (yf - yi) / tf**3 + 6 * vi / tf**2)) == 0
    rng = np.random.default_rng(0)
    for _ in range(20):
        vals = dict(zip((yi, vi, yf, tf), rng.uniform([-1, -1, -1, 0.1], [1, 1, 1, 1])))
        c = Cubic.to_rest(vals[yi], vals[vi], vals[yf], vals[tf])
        assert c.acceleration(0.0) == pytest.approx(float(acc0.subs(vals)))
        assert c.jerk == pytest.approx(float(jerk0.subs(vals)))
        assert c.position(vals[tf]) == pytest.approx(vals[yf])
        assert c.velocity(vals[tf]) == pytest.approx(0.0, abs=1e-12)


def test_a_swing_reaches_the_apex_at_half_and_lands_at_rest():
    ss, h, dt = 0.7, 0.07, 0.01
    pos, vel = np.array([0.0, 0.1, 0.0]), np.zeros(3)
    landing = np.array([0.2, 0.1])
    zs = []
    for k in range(70):
        now, pos, vel = swing_step(pos, vel, landing, k * dt, ss, h, 0.0, dt)
        zs.append(pos[2])
        if k == 34:  # after 0.35 s: the apex
            assert pos[2] == pytest.approx(h, abs=1e-12) and vel[2] == pytest.approx(0.0, abs=1e-9)
    assert pos == pytest.approx([0.2, 0.1, 0.0], abs=1e-12) and vel == pytest.approx(np.zeros(3), abs=1e-9)
    assert max(zs) == pytest.approx(h, abs=1e-12) and min(zs) >= -1e-12


def test_a_step_across_the_apex_switches_the_z_target():
    # a 0.1 s step from 0.3 s crosses the apex at 0.35 s
    pos, vel = np.array([0.0, 0.0, 0.06]), np.array([0.0, 0.0, 0.1])
    _, p, v = swing_step(pos, vel, np.zeros(2), 0.3, 0.7, 0.07, 0.0, 0.1)
    rise = Cubic.to_rest(0.06, 0.1, 0.07, 0.05)
    fall = Cubic.to_rest(0.07, 0.0, 0.0, 0.35)
    assert rise.position(0.05) == pytest.approx(0.07)
    assert p[2] == pytest.approx(fall.position(0.05)) and v[2] == pytest.approx(fall.velocity(0.05))
