"""The linear family's model against independent truth: the zero-order hold against closed
forms, the condensed predictions against direct rollouts of the discrete model, and the
hot-start shift against plans the test builds itself."""

from __future__ import annotations

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Activation
from humoto_cli.families.linear.model import CONTROLS, LinearPlant, predictions
from humoto_cli.families.linear.system import LinearSystem, Signal, signals, zoh
from humoto_cli.mpc.shift import shift_active_set, shift_solution


@pytest.mark.parametrize("T", [0.001, 0.1, 0.37, 2.0])
def test_zoh_of_the_double_integrator_is_its_closed_form(T):
    A, B = zoh(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), T)
    np.testing.assert_allclose(A, [[1.0, T], [0.0, 1.0]], rtol=0, atol=1e-14)
    np.testing.assert_allclose(B, [[T * T / 2], [T]], rtol=1e-13, atol=1e-16)


@pytest.mark.parametrize("T", [0.05, 0.4, 1.3])
def test_zoh_of_the_harmonic_oscillator_is_its_closed_form(T):
    """ẍ = -ω² x + u: A = [[cos ωT, sin ωT / ω], [-ω sin ωT, cos ωT]],
    B = [(1 - cos ωT) / ω², sin ωT / ω]."""
    w = 2.5
    A, B = zoh(np.array([[0.0, 1.0], [-w * w, 0.0]]), np.array([[0.0], [1.0]]), T)
    c, s = np.cos(w * T), np.sin(w * T)
    np.testing.assert_allclose(A, [[c, s / w], [-w * s, c]], atol=1e-13)
    np.testing.assert_allclose(B, [[(1 - c) / w**2], [s / w]], atol=1e-13)


def random_system(rng, n=4, m=2, p=3) -> LinearSystem:
    A, B = rng.normal(size=(n, n)) * 0.5, rng.normal(size=(n, m))
    C, D = rng.normal(size=(p, n)), rng.normal(size=(p, m))
    return LinearSystem(signals({"a": ["x", "y"], "b": 2}), signals({"u1": 1, "u2": ["k"]}), signals({"y1": 2, "y2": ["z"]}),
                        A, B, A, B, C, D)


def test_condensed_signals_equal_a_direct_rollout():
    """Every named signal's ``X x_0 + U v_u`` equals the rollout ``x_{k+1} = A x_k + B u_k``,
    ``y_{k+1} = C x_{k+1} + D u_k`` of random data, interval by interval."""
    rng = np.random.default_rng(3)
    sys, N = random_system(rng), 6
    x0, vu = rng.normal(size=sys.n), rng.normal(size=N * sys.m)
    u = vu.reshape(N, sys.m)
    xs, ys, x = [], [], x0
    for k in range(N):
        x = sys.A @ x + sys.B @ u[k]
        xs.append(x)
        ys.append(sys.C @ x + sys.D @ u[k])
    truth = {"a": np.array(xs)[:, 0:2], "b": np.array(xs)[:, 2:4], "u1": u[:, 0:1], "u2": u[:, 1:2],
             "y1": np.array(ys)[:, 0:2], "y2": np.array(ys)[:, 2:3]}
    preds = predictions(sys, N)
    assert set(preds) == set(truth)
    for name, p in preds.items():
        value = p.at(x0).value(vu).reshape(N, -1)
        np.testing.assert_allclose(value, truth[name], rtol=1e-12, atol=1e-12, err_msg=name)


def test_components_select_the_rows_of_one_named_component():
    rng = np.random.default_rng(4)
    sys, N = random_system(rng), 5
    x0, vu = rng.normal(size=sys.n), rng.normal(size=N * sys.m)
    a = predictions(sys, N)["a"].at(x0)
    np.testing.assert_array_equal(a.component("y").value(vu), a.value(vu).reshape(N, 2)[:, 1])
    with pytest.raises(ValueError, match=r"no component \.z \(components: \.x, \.y\)"):
        a.component("z")


def _plant(sys: LinearSystem, N: int, references=None) -> LinearPlant:
    return LinearPlant(sys, N, 100, 100, 1000, predictions(sys, N), {}, references or {})


def test_references_are_sampled_at_the_ends_of_the_intervals():
    rng = np.random.default_rng(5)
    sys = random_system(rng)
    step = _plant(sys, 4, {"r": lambda t: np.array([t, -t])}).form(300, np.zeros(sys.n))
    np.testing.assert_allclose(step.references["r"], [0.4, -0.4, 0.5, -0.5, 0.6, -0.6, 0.7, -0.7])


def test_the_hot_start_moves_the_plan_by_one_interval():
    """The previous plan ``(u_0 .. u_{N-1})`` becomes ``(u_1 .. u_{N-1}, 0)``; a task's active
    set on a two-row signal loses its first two rows, on one component its first row."""
    rng = np.random.default_rng(6)
    sys, N = random_system(rng), 5
    step = _plant(sys, N).form(0, np.zeros(sys.n))
    m = sys.m
    old = np.arange(1.0, N * m + 1)  # u_k = (2k + 1, 2k + 2)
    guess = shift_solution(old, step.variables, step.variables, step.layouts)
    np.testing.assert_array_equal(guess, np.concatenate([np.arange(m + 1.0, N * m + 1), np.zeros(m)]))
    acts = [Activation.LOWER, Activation.UPPER] + [Activation.INACTIVE] * (2 * N - 3) + [Activation.LOWER]
    a = step.expressions["a"]
    shifted = shift_active_set({"on_a": acts, "on_ay": acts[:N]}, {"on_a": a.layout, "on_ay": a.component("y").layout},
                               {"on_a": a.size, "on_ay": N})
    assert shifted["on_a"] == acts[2:] + [Activation.INACTIVE] * 2
    assert shifted["on_ay"] == acts[1:N] + [Activation.INACTIVE]
    assert step.variables == {CONTROLS: N * m}


def test_signals_stack_in_the_order_written():
    assert signals({"p": ["x", "y"], "v": 3, "w": ["a"]}) == (Signal("p", 0, 2, ("x", "y")), Signal("v", 2, 3), Signal("w", 5, 1, ("a",)))
