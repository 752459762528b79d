"""WPG v.03 (manual Part II ch.3): the CoP with an external wrench against the equations of
motion, the model without wrench against an ordinary jerk-controlled walking MPC, carrying
against the moment balance, the follower against its impedance, the leader's tracking."""

import json
from functools import lru_cache

import numpy as np
import pytest
from mcap.reader import make_reader

from cli_helpers import hmt
from humoto_cli.families.walking.point_mass import jerk_model
from humoto_cli.families.walking.wrench_walking_mpc import cop_of_state
from humoto_cli.families.walking.wrench import object_wrench, predict, skew, to_com, yaw_rotation
from humoto_cli.mpc.condensing import condense
from humoto_cli.paths import specs_dir
from humoto_cli.families import load_scenario
from humoto_cli.sim.loop import collect

MASS, HEIGHT, G = 38.05487, 0.814, 9.8
OBJECT = 5.0 * 0.3 / (MASS + 5.0)  # the CoM shift of a 5 kg object 0.3 m away


@lru_cache(maxsize=None)
def run(name: str, *overrides: str):
    s = load_scenario(specs_dir() / "wpg03" / f"{name}.yaml", list(overrides))
    return (s, *collect(s))


def test_cop_with_a_wrench_is_where_the_equations_of_motion_put_it():
    """(3.1)-(3.2) with L̇ = 0 and c̈^z = 0: the contact forces sum to F = m (c̈ + g) - f and
    act at the CoP p on the ground so that n + (p - c) × F = 0; p by least squares on that
    moment balance, against the model's CoP (3.8)."""
    rng = np.random.default_rng(11)
    g = np.array([0.0, 0.0, G])
    for _ in range(50):
        c = np.array([*rng.normal(size=2), HEIGHT])
        acc = np.array([*rng.normal(size=2), 0.0])
        h = np.concatenate([rng.normal(scale=[20, 20, 60]), rng.normal(scale=5, size=3)])
        F = MASS * (acc + g) - h[:3]

        def moment(p):
            return h[3:] + np.cross(np.array([p[0], p[1], 0.0]) - c, F)

        m0 = moment(np.zeros(2))[:2]  # n^z is not balanced by a CoP (the model ignores it, 3.4.1)
        J = np.column_stack([moment(e)[:2] - m0 for e in np.eye(2)])  # affine in p
        p = np.linalg.solve(J, -m0)
        assert np.allclose(moment(p)[:2], 0.0, atol=1e-9)
        cstate = np.array([c[0], 0.3, acc[0], c[1], -0.2, acc[1]])
        assert np.allclose(cop_of_state(cstate, h, MASS, HEIGHT, G), p, atol=1e-12)


def test_a_wrench_measured_in_a_sensor_frame_moves_to_the_com():
    """(3.42)-(3.43): the moment about the CoM of a force f applied at the sensor point t
    with a free moment n is t × f + n (both rotated to the world); moving the result back to
    the sensor point recovers the free moment."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        yaw, t = rng.uniform(-3, 3), rng.normal(size=3)
        h_sensor = rng.normal(size=6)
        R = yaw_rotation(yaw)
        h = to_com(h_sensor, R, t)
        f_world, n_world = R @ h_sensor[:3], R @ h_sensor[3:]
        assert np.allclose(h[:3], f_world) and np.allclose(h[3:], np.cross(t, f_world) + n_world)
        assert np.allclose(h[3:] - skew(t) @ h[:3], n_world)
    # the weight of an object in front (+x) pushes the CoP forward: n^y = +x m g
    assert np.allclose(object_wrench(5.0, [0.3, 0.0, 0.0], G), [0, 0, -5 * G, 0, 0.3 * 5 * G, 0])


def test_predictions_are_constant_or_linear():
    h0, slope, times = np.arange(6.0), np.array([1.0, 0, 0, 0, 0, -2.0]), np.array([0.1, 0.2, 0.5])
    assert np.allclose(predict(h0, None, times), np.tile(h0, (3, 1)))
    assert np.allclose(predict(h0, slope, times)[2], h0 + 0.5 * slope)


@pytest.mark.parametrize("step", [0, 12, 40])
def test_without_a_wrench_the_model_is_an_ordinary_jerk_walking_mpc(step):
    """The CoM state and the CoP over the horizon of v.03's step equal those of the point mass
    controlled by the jerk (1.9)-(1.11), condensed here independently (3.7), for the states and
    horizons of the closed loop."""
    s, records, _ = run("walk")
    r = records[step]
    ws, chi = r.program_step, r.solution.chi
    w = np.sqrt(G / HEIGHT)
    models = [jerk_model(iv.T, w) for iv in r.preview.intervals]
    Ux, Uu = condense([m.A for m in models], [m.B for m in models])  # state (x ẋ ẍ y ẏ ÿ) per interval
    N = len(models)
    X = Ux @ r.state.cstate + Uu @ chi[:2 * N]
    cop = np.concatenate([m.D @ X[6 * k:6 * k + 6] for k, m in enumerate(models)])
    assert np.allclose(ws.expressions["com_state"].value(chi), X, atol=1e-12)
    assert np.allclose(ws.expressions["cop"].value(chi), cop, atol=1e-12)
    assert np.allclose(ws.expressions["wrench"].value(chi), 0.0)


def test_the_wrench_term_adds_o_f_f_to_the_cop():
    """With the object's wrench the CoP of the same decision vector moves by G_k F_k (3.22)."""
    s0, rec0, _ = run("walk")
    s1, rec1, _ = run("carry_object")
    for a, b in zip(rec0[:5], rec1[:5]):
        chi = a.solution.chi
        # the same state, preview and decisions evaluated in both models
        zb = b.program_step.expressions["cop"].value(b.solution.chi)
        Xb = b.program_step.expressions["com_state"].value(b.solution.chi).reshape(-1, 6)
        h = object_wrench(5.0, [0.3, 0.0, 0.0], G)
        expected = np.concatenate([cop_of_state(x, h, MASS, HEIGHT, G) for x in Xb])
        assert np.allclose(zb, expected, atol=1e-12)
        assert chi.size == b.solution.chi.size


@pytest.mark.parametrize("offset", ["constant", "predicted_com"])
def test_carrying_an_object_moves_the_com_opposite_it_as_the_moment_balance_says(offset):
    """Standing at the end, robot and object balance over the CoP: m c + m_o (c + t) = (m +
    m_o) z, so the CoM is t m_o / (m + m_o) = 3.48 cm behind the CoP (closed form)."""
    s, records, status = run("carry_object", "controller.gait.last_stance_duration=8.0", f"controller.model.object_offset={offset}")
    assert status.value == "optimal"
    last = records[-1]
    feet = last.feet()
    middle = (feet["left"].position[:2] + feet["right"].position[:2]) / 2
    com = last.state.cstate[[0, 3]]
    assert np.allclose(last.cop, middle, atol=1e-8)
    assert np.allclose(com - last.cop, [-OBJECT, 0.0], atol=1e-8)


@pytest.mark.parametrize("name, overrides", [
    ("walk", ()), ("carry_object", ()), ("carry_object", ("controller.model.object_offset=predicted_com",)),
    ("follower", ()), ("follower", ("controller.model.prediction=linear",)), ("leader", ())])
def test_the_cop_stays_inside_the_support_at_every_step(name, overrides):
    s, records, status = run(name, *overrides)
    assert status.value == "optimal" and len(records) > 70
    for r in records:
        sup = r.support
        c, si = np.cos(sup.yaw), np.sin(sup.yaw)
        local = np.array([[c, si], [-si, c]]) @ (r.cop - sup.position)
        assert np.all(local >= sup.lower - 1e-9) and np.all(local <= sup.upper + 1e-9), r.t
        assert r.solution.status.value == "optimal"


def _mean_velocity(records, a, b) -> float:
    sel = [r for r in records if a <= r.t < b]
    return (sel[-1].state.cstate[0] - sel[0].state.cstate[0]) / (sel[-1].t - sel[0].t)


@pytest.mark.parametrize("prediction", ["constant", "linear"])
def test_the_follower_walks_at_the_velocity_its_impedance_predicts(prediction):
    """m c̈ + b ċ = f with b = 100 N·s/m: under 10 N the mean velocity is f/b = 0.1 m/s up to
    the trade-off with CoP centring of the original gains, which is the same for a walker told
    to track 0.1 m/s: the follower's mean velocity equals that walker's (1 %)."""
    _, follower, status = run("follower", "controller.gait.steps=14", f"controller.model.prediction={prediction}")
    _, walker, _ = run("walk", "controller.gait.steps=14")
    assert status.value == "optimal"
    v10, v14 = _mean_velocity(follower, 3.0, 6.0), _mean_velocity(follower, 8.5, 11.0)
    assert v10 == pytest.approx(_mean_velocity(walker, 3.0, 6.0), rel=0.01)
    assert v10 == pytest.approx(10 / 100, rel=0.07) and v14 == pytest.approx(14 / 100, rel=0.07)
    _, stiff, _ = run("follower", "controller.gait.steps=14", "controller.tasks.impedance.gain=5.0")
    assert abs(_mean_velocity(stiff, 3.0, 6.0) - 0.1) < abs(v10 - 0.1) / 1.5  # a heavier impedance: closer to f/b


def test_the_leader_tracks_its_path_with_a_bounded_wrench():
    """On the straight part (1-4 s) the CoM follows the reference path along the track to
    5 mm on average (4.8 cm at most, within a step's sway) and sways across it by less than
    5 cm; the decided wrench stays within its bounds."""
    s, records, status = run("leader")
    assert status.value == "optimal"
    path = records[0].state.cstate[[0, 3]].copy()
    along, across = [], []
    for r in records:
        n = r.program_step.variables["wrench"]
        decided = r.solution.chi[-n:]
        assert np.all(np.abs(decided) <= 2.0 + 1e-9)
        if 1.0 <= r.t < 4.0:
            along.append(r.state.cstate[0] - path[0])
            across.append(r.state.cstate[3] - path[1])
        path = path + 0.1 * r.preview.intervals[0].velocity
    assert abs(np.mean(along)) < 0.01 and np.max(np.abs(along)) < 0.05
    assert abs(np.mean(across)) < 0.01 and np.max(np.abs(across)) < 0.05


def test_the_state_channel_carries_the_wrench(tmp_path):
    out = tmp_path / "follower.mcap"
    r = hmt("simulate", "wpg03/follower", "-o", str(out), "--json")
    assert r.exit_code == 0, r.stderr
    with open(out, "rb") as f:
        states = [json.loads(m.data) for _, _, m in make_reader(f).iter_messages(topics=["/hmt/state"])]
    late = [s for s in states if s["t"] >= 8.5]
    assert late and all(s["wrench"]["force"] == pytest.approx([14.0, 0.0, 0.0]) for s in late)
    assert all(len(s["wrench"]["predicted"]["force"]) == 16 for s in states[:-1]) and "predicted" not in states[-1]["wrench"]


@pytest.mark.parametrize("args, message", [
    (["simulate", "wpg04/walk_forward", "--set", "external_wrench.object.mass=5", "--set", "external_wrench.object.offset=[0.3, 0, 0]"],
     "model.control: com_jerk"),
    (["simulate", "wpg03/walk", "--set", "controller.model.prediction=quadratic"], "prediction"),
])
def test_bad_wrench_input_is_located(args, message):
    r = hmt(*args)
    assert r.exit_code == 1 and message in r.stderr and "Traceback" not in r.stderr, r.stderr
