"""Disturbances and plant mismatch (``disturbances``, ``plant``): each checked against an
independent truth — the undisturbed run, a direct rollout, a numerical integration of the
equations of motion — and their errors located."""

import json

import jsonschema
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cli_helpers import hmt
from humoto_cli.errors import SpecError
from humoto_cli.families import load_scenario
from humoto_cli.paths import resolve_spec
from humoto_cli.sim.loop import collect
from humoto_cli.sim.run import simulate
from test_simulation_log import read

WALK = resolve_spec("wpg04/walk_forward")


def records(source, *overrides, max_steps=None):
    recs, status = collect(load_scenario(resolve_spec(source) or source, list(overrides)), max_steps=max_steps)
    return recs


def disturb(*entries: str) -> str:
    return "disturbances=[" + ", ".join(entries) + "]"


def cstates(recs):
    return np.array([r.state.cstate for r in recs])


@pytest.mark.parametrize("entry", ["{push: {at: 1.0, velocity: [0, 0]}}", "{force: {from: 0.5, duration: 1, force: [0, 0]}}",
                                   "{noise: {std: {com_position: 0}, seed: 1}}", "{delay: {steps: 0}}"])
def test_a_null_disturbance_gives_exactly_the_undisturbed_run(entry):
    plain, disturbed = records("wpg04/walk_forward", max_steps=30), records("wpg04/walk_forward", disturb(entry), max_steps=30)
    assert np.array_equal(cstates(plain), cstates(disturbed))
    assert np.array_equal([r.cop for r in plain], [r.cop for r in disturbed])


def test_a_push_changes_the_velocity_at_its_step_and_nothing_before():
    plain = records("wpg04/walk_forward", max_steps=16)
    pushed = records("wpg04/walk_forward", disturb("{push: {at: 1.5, velocity: [0.02, -0.3]}}"), max_steps=16)
    k = 15
    assert np.array_equal(cstates(plain[:k]), cstates(pushed[:k]))
    expected = plain[k].state.cstate + [0, 0.02, 0, 0, -0.3, 0]  # position and CoP-made acceleration unchanged
    assert np.array_equal(pushed[k].state.cstate, expected)
    assert pushed[k].disturbance == {"push": [0.02, -0.3]} and all(r.disturbance is None for r in pushed[:k])


def test_an_impulse_is_divided_by_the_simulated_robot_mass():
    s = load_scenario(WALK, [disturb("{push: {at: 0.5, impulse: [0, 8]}}"), "plant={robot.mass: 40}"])
    recs, _ = collect(s, max_steps=6)
    plain = records("wpg04/walk_forward", max_steps=6)
    assert recs[5].state.cstate[4] - plain[5].state.cstate[4] == pytest.approx(8 / 40, abs=1e-15)
    assert s.robot.mass != 40  # the controller keeps its model


def test_pepper_is_pushed_at_its_base():
    plain = records("pepper/line", max_steps=11)
    pushed = records("pepper/line", disturb("{push: {at: 1.0, velocity: [0.1, 0.05]}}"), max_steps=11)
    assert np.array_equal(pushed[10].state.base[:, 1], plain[10].state.base[:, 1] + [0.1, 0.05])
    assert np.array_equal(pushed[10].state.body, plain[10].state.body)


def _lip(w, z0, z1, T, a, on):
    """ẍ = ω² (x - z(t)) + a while ``on(t)``, z linear from z0 to z1 over T (both axes)."""
    def f(t, y):
        x, v = y[:2], y[2:]
        z = z0 + (z1 - z0) * t / T
        return np.concatenate([v, w * w * (x - z) + (a if on(t) else 0.0)])
    return f


@pytest.mark.parametrize("start, duration", [(1.0, 0.1), (1.03, 0.05)])
def test_a_force_over_a_control_period_matches_the_integrated_equations_of_motion(start, duration):
    force, k = np.array([20.0, -30.0]), 10
    s = load_scenario(WALK, [disturb(f"{{force: {{from: {start}, duration: {duration}, force: [20, -30]}}}}")])
    recs, _ = collect(s, max_steps=k + 2)
    plain = records("wpg04/walk_forward", max_steps=k + 2)
    assert np.array_equal(recs[k].state.cstate, plain[k].state.cstate)
    c, w, T = recs[k].state.cstate, np.sqrt(9.8 / 0.814), 0.1
    z0, z1 = c[[0, 3]] - c[[2, 5]] / w**2, recs[k].plan()["cop"][0]
    a, t0 = force / s.robot.mass, start - k * T
    on = lambda t: t0 - 1e-12 <= t <= t0 + duration + 1e-12  # noqa: E731
    sol = solve_ivp(_lip(w, z0, z1, T, a, on), (0, T), np.concatenate([c[[0, 3]], c[[1, 4]]]), rtol=1e-12, atol=1e-14,
                    max_step=1e-3, method="DOP853")
    x, v = sol.y[:2, -1], sol.y[2:, -1]
    after = recs[k + 1].state.cstate
    assert after[[0, 3]] == pytest.approx(x, abs=1e-11) and after[[1, 4]] == pytest.approx(v, abs=1e-10)
    # the state's acceleration is the CoP's part, ω² (c - z): the CoP follows its command
    assert after[[0, 3]] - after[[2, 5]] / w**2 == pytest.approx(z1, abs=1e-10)
    assert recs[k].disturbance == {"force": pytest.approx(list(force * duration / T))}


@pytest.mark.parametrize("source, state, mass", [("wpg03/walk", lambda r: r.state.cstate.reshape(2, 3), lambda s: s.robot.mass),
                                                  ("pepper/line", lambda r: r.state.base, lambda s: s.robot.base.mass)])
def test_a_force_on_a_jerk_controlled_mass_adds_its_kinematics(source, state, mass):
    """A constant extra acceleration ``a`` over ``[s0, s1]`` of the period ``T``: the
    velocity gains ``a (s1 - s0)``, the position ``a ((T - s0)² - (T - s1)²) / 2``."""
    s = load_scenario(resolve_spec(source), [disturb("{force: {from: 0.52, duration: 0.05, force: [6, -4]}}")])
    recs, _ = collect(s, max_steps=7)
    plain = records(source, max_steps=7)
    a, T, s0, s1 = np.array([6.0, -4.0]) / mass(s), 0.1, 0.02, 0.07
    delta = state(recs[6]) - state(plain[6])
    assert delta[:, 1] == pytest.approx(a * (s1 - s0), abs=1e-14)
    assert delta[:, 0] == pytest.approx(a * ((T - s0) ** 2 - (T - s1) ** 2) / 2, abs=1e-14)
    assert delta[:, 2] == pytest.approx(0, abs=1e-14)


def test_noise_is_reproducible_by_its_seed_and_reaches_only_the_controller():
    noise = lambda seed: disturb(f"{{noise: {{std: {{com_position: 0.002, com_velocity: [0.01, 0.02]}}, seed: {seed}}}}}")  # noqa: E731
    a, b, c = (records("wpg04/walk_forward", noise(seed), max_steps=20) for seed in (7, 7, 8))
    assert np.array_equal(cstates(a), cstates(b)) and not np.array_equal(cstates(a), cstates(c))
    drawn = np.random.default_rng(7).normal(0.0, [0.002, 0.002])
    assert a[0].disturbance["noise"]["com_position"] == list(drawn)
    assert set(a[0].disturbance["noise"]) == {"com_position", "com_velocity"}
    # the first state is the true one, the plan reacts to the noisy one
    plain = records("wpg04/walk_forward", max_steps=2)
    assert np.array_equal(a[0].state.cstate, plain[0].state.cstate) and not np.array_equal(a[1].cop, plain[1].cop)


def test_a_delay_applies_the_plan_of_k_steps_before():
    recs = records("wpg04/walk_forward", disturb("{delay: {steps: 2}}"), max_steps=10)
    # the CoP at step j is the end point of the first interval the robot applied: step (j - 1) - 2's plan
    assert len(recs) == 10
    for j in range(1, 10):
        assert np.array_equal(recs[j].cop, recs[max(j - 3, 0)].plan()["cop"][0])
    assert recs[0].disturbance == {"delay": 2}


def test_the_plant_moves_and_the_controller_measures_it():
    """An initial CoM 1 cm to the left in the plant: the controller's first plan starts from it."""
    s = load_scenario(WALK, ["plant={robot.initial_state.com.position: [0.0, 0.01, 0.814]}"])
    recs, _ = collect(s, max_steps=3)
    assert recs[0].state.cstate[3] == 0.01 and s.initial.cstate[3] == 0.0
    moved = load_scenario(WALK, ["robot.initial_state.com.position=[0.0, 0.01, 0.814]"])
    assert np.array_equal(cstates(recs), cstates(collect(moved, max_steps=3)[0]))


def test_the_log_records_the_disturbance_at_its_step(tmp_path):
    out = tmp_path / "push.mcap"
    r = hmt("simulate", "wpg04/push_recovery", "-o", str(out), "--json")
    assert r.exit_code == 0, r.stderr
    schemas, messages, _, _ = read(out)
    states = [m for _, m in messages["/hmt/state"]]
    validator = jsonschema.Draft202012Validator(schemas["/hmt/state"])
    for m in states:
        validator.validate(m)
    pushed = [m for m in states if "disturbance" in m]
    assert [(m["t"], m["disturbance"]) for m in pushed] == [(2.2, {"push": [0.0, 0.1]})]
    assert messages["/hmt/run"][-1][1]["outcome"] == "completed"


@pytest.mark.parametrize("overrides, where, message", [
    (["robot.mass=null", disturb("{push: {at: 1, impulse: [1, 0]}}")], "disturbances[0].push.impulse", "robot's 'mass'"),
    (["robot.mass=null", disturb("{force: {from: 1, duration: 1, force: [1, 0]}}")], "disturbances[0].force.force", "robot's 'mass'"),
    ([disturb("{push: {at: 1.05, velocity: [1, 0]}}")], "disturbances[0].push.at", "not a multiple of T_s"),
    ([disturb("{push: {at: 1, velocity: [1, 0], impulse: [1, 0]}}")], "disturbances[0]", "exactly one"),
    ([disturb("{noise: {std: {com_jerk: 1}}}")], "disturbances[0].noise.std.com_jerk", "com_position"),
    ([disturb("{delay: {steps: 1}}", "{delay: {steps: 2}}")], "disturbances[1].delay", "at most one"),
    (["plant={controller.horizon.T_s: 0.05}"], "plant", "the plant runs at the controller's control period"),
])
def test_bad_disturbances_are_located_errors(overrides, where, message):
    with pytest.raises(SpecError) as exc:
        load_scenario(WALK, overrides)
    text = str(exc.value)
    assert where in text and message in text, text
    r = hmt("simulate", "wpg04/walk_forward", *[a for o in overrides for a in ("--set", o)])
    assert r.exit_code == 1 and r.stderr.strip()


def test_a_bad_plant_value_is_located_at_its_plant_key(tmp_path):
    path = tmp_path / "mismatch.yaml"
    path.write_text("kind: scenario\ncontroller: wpg04/controller\nreferences: {com_velocity: [0.1, 0.0]}\nplant:\n"
                    "  robot.mass: 40\n  robot.feet.foot_length: -1\n")
    with pytest.raises(SpecError) as exc:
        load_scenario(path)
    assert str(exc.value).startswith(f"{path}:6:3: feet.foot_length: Input should be greater than 0")


def test_a_zero_push_completes_and_the_shipped_push_is_recovered_by_stepping_only():
    ok = simulate(load_scenario(resolve_spec("wpg04/push_recovery"), ["disturbances.0.push.velocity=[0, 0]"]))
    assert ok.outcome.outcome == "completed"
    assert simulate(load_scenario(resolve_spec("wpg04/push_recovery"))).outcome.outcome == "completed"
    fixed = simulate(load_scenario(resolve_spec("wpg04/push_recovery"), ["controller=controller_fixed_footsteps.yaml"]))
    assert fixed.outcome.outcome == "fell" and fixed.outcome.t > 2.2


def test_the_robot_in_the_log_is_the_plant():
    """With a heavier plant the same impulse moves the logged robot less than the model would."""
    light = records("wpg04/walk_forward", disturb("{push: {at: 0.5, impulse: [0, 4]}}"), max_steps=6)
    heavy = records("wpg04/walk_forward", disturb("{push: {at: 0.5, impulse: [0, 4]}}"), "plant={robot.mass: 80}", max_steps=6)
    plain = records("wpg04/walk_forward", max_steps=6)
    assert heavy[5].state.cstate[4] - plain[5].state.cstate[4] == pytest.approx(4 / 80, abs=1e-15)
    assert light[5].state.cstate[4] - plain[5].state.cstate[4] == pytest.approx(4 / 38.05487, abs=1e-15)
    assert json.dumps(heavy[5].disturbance) == json.dumps({"push": [0.0, 4 / 80]})


def test_the_linear_family_takes_pushes_on_its_velocity_state_noise_and_a_plant():
    plain = records("linear/double_integrator", max_steps=11)
    pushed = records("linear/double_integrator", disturb("{push: {at: 1.0, velocity: [0.5, -0.25]}}"), max_steps=11)
    assert np.array_equal(pushed[10].x, plain[10].x + [0, 0, 0.5, -0.25]) and np.array_equal(pushed[9].x, plain[9].x)
    noisy = records("linear/double_integrator", disturb("{noise: {std: {position: [0.01, 0.02]}, seed: 4}}"), max_steps=3)
    assert noisy[0].disturbance["noise"]["position"] == list(np.random.default_rng(4).normal(0.0, [0.01, 0.02]))
    # a plant whose actuation is half as strong: the same control moves it half as fast
    half = "plant={controller.model.B: [[0.0025, 0], [0, 0.0025], [0.05, 0], [0, 0.05]]}"
    weak = records("linear/double_integrator", half, max_steps=2)
    assert np.array_equal(weak[0].u, plain[0].u)
    assert weak[1].x[2:] == pytest.approx(plain[1].x[2:] / 2, abs=1e-15)
    with pytest.raises(SpecError, match=r"disturbances\[0\].force: the linear family's model takes no force"):
        load_scenario(resolve_spec("linear/double_integrator"), [disturb("{force: {from: 0, duration: 1, force: [1, 0]}}")])
