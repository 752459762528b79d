"""The linear family's MPC in closed loop against an independent formulation: every step's
solution equals the same MPC written here with cvxpy (states and controls as variables, the
dynamics as constraints, level 1 as constraints, level 2 as weighted least squares), the
closed loop equals this test's own rollout of those solutions, and level-1 bounds hold at
every step of the shipped specs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from humoto_cli.families import load_scenario
from humoto_cli.paths import resolve_spec
from humoto_cli.sim.run import simulate

cvxpy = pytest.importorskip("cvxpy")
signal = pytest.importorskip("scipy.signal")

# A damped cart on a spring with two forces (the second through a gear of 0.5), its position
# measured with a feed-through of the first force; continuous dynamics, T_s = T / 2.
CONTROLLER = """\
kind: mpc
horizon: {N: 12, T: 0.2, T_s: 0.1}
model:
  type: linear
  states: {position: 1, velocity: [v]}
  controls: {force: [f1, f2]}
  outputs: {sensor: 1}
  A_c: [[0, 1], [-2.0, -0.3]]
  B_c: [[0, 0], [1.0, 0.5]]
  C: [[1.0, 0.2]]
  D: [[0.1, 0]]
regions:
  speed: {lower: -0.8, upper: 0.8}
tasks:
  force_limits: {expression: force, lower: [-1.0, -2.0], upper: [1.0, 2.0]}
  speed_limit: {expression: velocity, within: speed}
  follow: {expression: sensor, track: goal, gain: 2.0}
  effort: {expression: force, track: 0.0, gain: 0.3}
  push: {expression: force.f2 - force.f1, track: 0.1}
hierarchy:
  - [force_limits, speed_limit]
  - [follow, {task: effort, weight: 0.5}, push]
"""
SCENARIO = """\
kind: scenario
controller: controller.yaml
initial_state: {position: 0.5, velocity: [0.6]}
references:
  goal: [{at: 0.0, value: [1.5]}, {at: 1.3, value: [-1.0]}]
duration: 3.0
"""


@pytest.fixture
def scenario(tmp_path: Path):
    (tmp_path / "controller.yaml").write_text(CONTROLLER)
    (tmp_path / "scenario.yaml").write_text(SCENARIO)
    return load_scenario(tmp_path / "scenario.yaml")


def closed_loop(scenario) -> list:
    """The records of a run of ``scenario`` through the project's closed loop."""
    records = []
    result = simulate(scenario, None, on_step=records.append)
    assert result.status.value == "optimal", result.message
    return records


def discrete(T: float):
    A_c, B_c = np.array([[0, 1], [-2.0, -0.3]]), np.array([[0, 0], [1.0, 0.5]])
    A, B, *_ = signal.cont2discrete((A_c, B_c, np.eye(2), np.zeros((2, 2))), T, method="zoh")
    return A, B


def reference_mpc(x0: np.ndarray, t: float) -> np.ndarray:
    """The controls ``(u_0 .. u_{N-1})`` of the controller above at state ``x0`` and time
    ``t``, formulated directly."""
    N, T = 12, 0.2
    A, B = discrete(T)
    C, D = np.array([[1.0, 0.2]]), np.array([[0.1, 0.0]])
    X, U = cvxpy.Variable((N + 1, 2)), cvxpy.Variable((N, 2))
    goal = [1.5 if t + (k + 1) * T < 1.3 - 1e-12 else -1.0 for k in range(N)]
    cons = [X[0] == x0]
    cost = 0
    for k in range(N):
        cons += [X[k + 1] == A @ X[k] + B @ U[k], U[k, 0] >= -1, U[k, 0] <= 1, U[k, 1] >= -2, U[k, 1] <= 2,
                 X[k + 1, 1] >= -0.8, X[k + 1, 1] <= 0.8]
        y = C @ X[k + 1] + D @ U[k]
        cost += 4.0 * cvxpy.sum_squares(y - goal[k]) + 0.5 * 0.09 * cvxpy.sum_squares(U[k]) + cvxpy.square(U[k, 1] - U[k, 0] - 0.1)
    cvxpy.Problem(cvxpy.Minimize(cost), cons).solve(solver="CLARABEL", tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
    return U.value.ravel()


def test_every_step_equals_an_independent_formulation(scenario):
    records = closed_loop(scenario)
    assert len(records) == 30
    active = 0
    for r in records:
        expected = reference_mpc(r.x, r.t)
        np.testing.assert_allclose(r.solution.chi, expected, atol=1e-6, err_msg=f"step {r.step}")
        active += np.any(np.abs(np.abs(expected.reshape(-1, 2)) - [1.0, 2.0]) < 1e-7)
    assert active >= 3  # the force limits bind at some steps: the comparison covers level 1


def test_the_closed_loop_is_the_rollout_of_the_first_controls(scenario):
    """``x_{k+1} = A_s x_k + B_s u_0`` at ``T_s = 0.1`` s from the initial state, with the
    solutions' first controls, equals the run's states."""
    records = closed_loop(scenario)
    A_s, B_s = discrete(0.1)
    x = np.array([0.5, 0.6])
    for r in records:
        np.testing.assert_allclose(r.x, x, atol=1e-12, err_msg=f"step {r.step}")
        assert r.t == pytest.approx(0.1 * r.step)
        x = A_s @ x + B_s @ r.solution.chi[:2]


@pytest.mark.parametrize("name", ["double_integrator", "quadrotor_hover", "mass_spring"])
def test_level_one_rows_hold_at_every_step(name):
    """Every row of level 1 (the limits of the robot) holds at every step's solution, its
    bounds checked here on the rows of the step's hierarchy.  (1e-7: in the closed loop,
    whose solver keeps its backend's workspace, DAQP leaves up to 4.2e-8 m/s on the
    quadrotor's speed rows at two steps that a fresh solver meets to 1e-15.)"""
    s = load_scenario(resolve_spec(f"linear/{name}"))
    for r in closed_loop(s):
        hierarchy, _ = s.program.hierarchy(r.program_step)
        for entry in hierarchy.levels[0].entries:
            task, value = entry.task, entry.task.A @ r.solution.chi
            assert np.all(value >= task.lower - 1e-7) and np.all(value <= task.upper + 1e-7), (r.step, task.name)
