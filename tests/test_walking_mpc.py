"""The condensed walking MPC (manual 2.1-2.31) against a direct rollout of the model."""

import numpy as np
import pytest

from humoto_cli.families.walking.point_mass import cop_position_model, omega
from humoto_cli.families.walking.walking_mpc import form_step
from humoto_cli.families.walking.feet import rotation
from humoto_cli.families.walking.stance_fsm import GaitTiming, StanceType
from walking_helpers import turning_horizons


def previews():
    """Horizons at every phase of a turning walk (DS, TDS, SS, the final DS)."""
    return turning_horizons(GaitTiming(num_steps=4), 100, 300, 20)


def rollout(preview, chi, c0, p0, w):
    """Footsteps, CoP (world), states and CoP velocities computed interval by interval."""
    N, M = len(preview.intervals), preview.M
    Z, P = chi[: 2 * N].reshape(N, 2), chi[2 * N:].reshape(M, 2)
    # each footstep in the frame of the preceding support stance (the last non-TDS before its TDS)
    steps, prev = [], p0
    for j, k in enumerate(preview.variable_steps):
        i = preview.intervals[k].state - 1  # the TDS
        while preview.states[i].type is StanceType.TDS:
            i -= 1
        prev = prev + rotation(preview.states[i].yaw) @ P[j]
        steps.append(prev)
    c, cops, states, dz = c0.copy(), [], [], []
    D_tilde = lambda c: np.array([c[0] - c[2] / w**2, c[3] - c[5] / w**2])  # noqa: E731
    for k, iv in enumerate(preview.intervals):
        made = [j for j, kk in enumerate(preview.variable_steps) if kk <= k]
        foot = steps[made[-1]] if made else p0
        z = foot + rotation(preview.interval_state(k).yaw) @ Z[k]
        dz.append((z - D_tilde(c)) / iv.T)  # (1.19)
        m = cop_position_model(iv.T, w)
        c = m.A @ c + m.B @ z
        assert D_tilde(c) == pytest.approx(z, abs=1e-12)  # the CoP at the interval's end is the control
        cops.append(z)
        states.append(c)
    return np.array(steps).ravel(), np.ravel(cops), np.array(states), np.ravel(dz)


@pytest.mark.parametrize("index", range(12))
def test_condensed_expressions_equal_the_rollout(index):
    p = previews()[index]
    rng = np.random.default_rng(index)
    c0 = rng.normal(scale=[0.1, 0.2, 0.5, 0.1, 0.2, 0.5])
    p0, h = rng.normal(size=2), 0.814
    w = omega(h)
    step = form_step(p, c0, h, p0)
    chi = rng.normal(scale=0.05, size=step.n)
    steps, cops, states, dz = rollout(p, chi, c0, p0, w)
    e = step.expressions
    assert e["footsteps"].value(chi) == pytest.approx(steps, abs=1e-12)
    assert e["cop"].value(chi) == pytest.approx(cops, abs=1e-12)
    assert e["com_state"].value(chi) == pytest.approx(states.ravel(), abs=1e-10)
    assert e["com_position"].value(chi) == pytest.approx(states[:, [0, 3]].ravel(), abs=1e-10)
    assert e["com_velocity"].value(chi) == pytest.approx(states[:, [1, 4]].ravel(), abs=1e-10)
    assert e["com_acceleration"].value(chi) == pytest.approx(states[:, [2, 5]].ravel(), abs=1e-10)
    assert e["cop_velocity"].value(chi) == pytest.approx(dz, abs=1e-9)
    cN = states[-1]
    assert e["capture_point_velocity_end"].value(chi) == pytest.approx([cN[1] + cN[2] / w, cN[4] + cN[5] / w], abs=1e-10)
    assert e["cop_local"].value(chi) == pytest.approx(chi[: 2 * p.intervals.__len__()])


def test_previews_cover_every_phase():
    kinds = {p.states[0].type for p in previews()}
    assert kinds == {StanceType.DS, StanceType.TDS, StanceType.LSS, StanceType.RSS}
    assert max(p.M for p in previews()) == 2


def test_subsampled_transition_reaches_the_interval_end():
    w, T = omega(0.814), 0.1
    rng = np.random.default_rng(1)
    c, z = rng.normal(size=6), rng.normal(size=2)
    full = cop_position_model(T, w)
    half = cop_position_model(T / 2, w, interval=T)
    # half of the interval twice, with the CoP velocity of the whole interval kept constant
    c_half = half.A @ c + half.B @ z
    dz = (z - np.array([c[0] - c[2] / w**2, c[3] - c[5] / w**2])) / T
    z_half = np.array([c_half[0] - c_half[2] / w**2, c_half[3] - c_half[5] / w**2])
    assert z_half == pytest.approx(z - dz * T / 2, abs=1e-12)  # the CoP moved linearly
    rest = cop_position_model(T / 2, w)  # from the half-way state, the rest as its own interval
    assert rest.A @ c_half + rest.B @ z == pytest.approx(full.A @ c + full.B @ z, abs=1e-12)
