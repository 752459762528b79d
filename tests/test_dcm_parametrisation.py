"""The walking MPC in the DCM parametrisation (:mod:`humoto_cli.families.walking.dcm`): the
same problem in other variables, so the same optimum as the CoP parametrisation (2.18) where
that one is well conditioned, and certified at horizons where that one is not."""

import math

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Status
from humoto_cli.errors import SpecError
from humoto_cli.families import load_scenario
from humoto_cli.families.walking import dcm
from humoto_cli.families.walking.dcm import DcmWalkingModel, dcm_axis, form_dcm_step, parametrisation
from humoto_cli.families.walking.point_mass import cop_position_axis, cop_position_model, omega
from humoto_cli.families.walking.stance_fsm import GaitTiming
from humoto_cli.families.walking.walking_mpc import form_step
from humoto_cli.mpc.affine import INTERVAL_HOLD, Layout, shift_rows
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import collect
from test_wpg04_scenarios import ORIGINAL, ORIGINAL_FIRST_COP
from walking_helpers import run, trajectory, turning_horizons

DCM = "controller.model.parametrisation=dcm"


def previews():
    """Horizons of a turning walk at every phase, with intervals of 25 to 100 ms: the first
    one shortened (T_s = 25 ms through a T = 100 ms grid), 50 ms TDS intervals."""
    return turning_horizons(GaitTiming(ss_ms=600, tds_ms=50, num_steps=4), 50, 25, 120)


@pytest.mark.parametrize("T, w", [(0.1, omega(0.814)), (0.03, 2.0), (0.25, 5.0)])
def test_the_dcm_relations_integrate_the_linear_cop(T, w):
    """Over one interval of (1.21)-(1.26): ξ and η as the module derives them, and the two
    expressions of d_k agree (its definition at the start and the mean at the end)."""
    A, B, _, _ = cop_position_axis(T, w)
    rng = np.random.default_rng(7)
    e, f = math.exp(w * T), math.exp(-w * T)
    a, ap = (e - 1) / (w * T), (1 - f) / (w * T)
    xi, eta, z = (lambda s: s[0] + s[1] / w), (lambda s: s[0] - s[1] / w), (lambda s: s[0] - s[2] / w**2)
    for _ in range(5):
        s, z1 = rng.normal(size=3), rng.normal()
        s1 = A @ s + B[:, 0] * z1
        assert z(s1) == pytest.approx(z1, abs=1e-13)
        assert xi(s1) == pytest.approx(e * xi(s) - (e - a) * z(s) - (a - 1) * z1, abs=1e-13)
        assert eta(s1) == pytest.approx(f * eta(s) - (f - ap) * z(s) - (ap - 1) * z1, abs=1e-13)
        assert (e * xi(s) - (e - a) * z(s)) / a == pytest.approx((xi(s1) + (a - 1) * z1) / a, abs=1e-13)


def test_the_cop_is_bidiagonal_in_the_dcm_with_bounded_coefficients():
    ax = dcm_axis((100,) * 64, omega(0.814))
    assert np.count_nonzero(np.triu(ax.cop_d, 1)) == 0 and np.count_nonzero(np.tril(ax.cop_d, -2)) == 0
    for U in (ax.cop_d, ax.state_d, ax.dz_d):
        assert np.max(np.abs(U)) < 100  # the CoP parametrisation's reach e^{ω N T} ≈ 4e9


@pytest.mark.parametrize("index", range(1, 120, 5))
def test_every_expression_equals_the_cop_parametrisations(index):
    p = previews()[index]
    rng = np.random.default_rng(index)
    c0 = rng.normal(scale=[0.1, 0.2, 0.5, 0.1, 0.2, 0.5])
    p0, h = rng.normal(size=2), 0.814
    cop, dcm = form_step(p, c0, h, p0), form_dcm_step(p, c0, h, p0)
    assert dcm.n == cop.n and list(dcm.expressions) == list(cop.expressions)
    y = np.concatenate([rng.normal(scale=0.3, size=2 * dcm.N) + np.tile(p0, dcm.N), rng.normal(scale=0.05, size=2 * dcm.M)])
    chi = dcm.to_cop(y)
    for name in cop.expressions:
        a, b = cop.expressions[name], dcm.expressions[name]
        assert b.value(y) == pytest.approx(a.value(chi), abs=1e-11), name
        assert b.layout == a.layout, name
    assert dcm.expressions["cop_local"].value(y) == pytest.approx(chi[: 2 * dcm.N], abs=1e-15)
    # the maps round-trip (from_cop integrates the unstable mode: for tests, at short horizons)
    assert dcm.from_cop(chi) == pytest.approx(y, abs=1e-11)
    other = rng.normal(scale=0.05, size=cop.n)
    assert dcm.to_cop(dcm.from_cop(other)) == pytest.approx(other, abs=1e-11)


@pytest.mark.parametrize("index", [0, 13, 31, 57])
def test_the_predicted_com_is_the_rollout_of_the_planned_cop(index):
    p = previews()[index]
    rng = np.random.default_rng(index)
    c0, p0, h = rng.normal(scale=[0.1, 0.2, 0.5, 0.1, 0.2, 0.5]), rng.normal(size=2), 0.814
    w = omega(h)
    dcm = form_dcm_step(p, c0, h, p0)
    y = np.concatenate([rng.normal(scale=0.3, size=2 * dcm.N), rng.normal(scale=0.05, size=2 * dcm.M)])
    z = dcm.expressions["cop"].value(y).reshape(-1, 2)
    states, c = [], c0
    for k, iv in enumerate(p.intervals):
        m = cop_position_model(iv.T, w)
        c = m.A @ c + m.B @ z[k]
        states.append(c)
    assert dcm.expressions["com_state"].value(y) == pytest.approx(np.ravel(states), abs=1e-12)


@pytest.mark.parametrize("name", ["walk_forward", "rotating_feet", "terminal_constraint", "terminal_constraint_3_levels", "turn"])
def test_the_same_optimum_as_the_cop_parametrisation_at_every_step(name):
    _, _, a, status_a = run(name)
    _, _, b, status_b = run(name, DCM)
    assert status_a is status_b is Status.OPTIMAL and len(a) == len(b)
    for ra, rb in zip(a, b):
        assert rb.solution.status is Status.OPTIMAL and not rb.solution.warnings
        assert rb.solution.chi == pytest.approx(ra.solution.chi, abs=1e-11)
        assert rb.solution.objectives == pytest.approx(ra.solution.objectives, rel=1e-9, abs=1e-14)
        assert rb.solution.active_set == ra.solution.active_set
    assert np.max(np.abs(trajectory(a) - trajectory(b))) <= 1e-11


@pytest.mark.parametrize("name", sorted(ORIGINAL))
def test_reproduces_the_original_implementation_in_the_dcm(name):
    """The regression test of test_wpg04_scenarios, with the same tolerance."""
    _, sim, records, _ = run(name, DCM)
    com, left, right, _ = ORIGINAL[name]
    state = sim.state
    got = np.concatenate([state.cstate, state.feet["left"].position[:2], state.feet["right"].position[:2]])
    ref = np.concatenate([com, left, right])
    assert np.linalg.norm(got - ref) <= 1e-10 * np.linalg.norm(ref)
    assert len(records) == 74
    assert records[-1].solution.chi[:2] == pytest.approx(ORIGINAL_FIRST_COP[name], rel=1e-6, abs=1e-12)


def _long(*overrides):
    s = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml", ["controller.horizon.N=64", *overrides])
    records, status = collect(s)
    return s, records, status


def test_a_long_horizon_is_certified_at_every_step_without_retries():
    s, records, status = _long()
    assert isinstance(s.model(), DcmWalkingModel)  # auto
    assert status is Status.OPTIMAL and len(records) == 26
    for r in records:
        assert r.solution.status is Status.OPTIMAL
        assert r.solution.warnings == []  # neither "weights span" nor "solved afresh"
        M, _, _, wts = r.hierarchy.levels[-1].stacked
        eff = wts * np.einsum("ij,ij->i", M, M)
        assert eff.max() / eff[eff > 0].min() < 1e4  # the CoP parametrisation: 2e19 .. 8e19
        # the record is in the spec's variables: the CoP of every interval in its support
        for k in range(len(r.preview.intervals)):
            lo, hi = r.preview.interval_state(k).cop_bounds
            zk = r.solution.chi[2 * k: 2 * k + 2]
            assert np.all(zk >= lo - 1e-9) and np.all(zk <= hi + 1e-9)


def test_the_steps_of_one_horizon_shape_share_their_matrices():
    """At every step of a horizon's shape (interval lengths, footsteps, yaws) and ω, each
    expression's matrix is the same read-only object, so the program keeps the compiled
    hierarchy and its levels' rows (what a solver caches its Hessians by); the matrices equal
    ones built afresh (every cache emptied), and only the offsets follow the state.  (The
    walk of the original, whose horizons repeat from one footstep to the next; at N = 64 its
    seven footsteps are all in every horizon, so no shape repeats within one run.)"""
    _, _, records, _ = run("walk_forward", DCM)
    by_shape: dict = {}
    for r in records:
        by_shape.setdefault(r.solved[0].preview.shape, []).append(r)
    repeated = [rs for rs in by_shape.values() if len(rs) > 1]
    assert sum(len(rs) for rs in repeated) >= len(records) // 2
    for rs in repeated:
        first = rs[0].solved[0]
        for cache in (dcm_axis, dcm._world, dcm._shape):
            cache.cache_clear()
        fresh = dcm._shape(first.preview.shape, first.omega)
        for r in rs[1:]:
            step = r.solved[0]
            for name in first.expressions:
                a, b = first.expressions[name], step.expressions[name]
                assert b.M is a.M and not b.M.flags.writeable, name
                assert b.M is not fresh.matrices[name] and np.array_equal(b.M, fresh.matrices[name]), name
            for la, lb in zip(rs[0].hierarchy.levels, r.hierarchy.levels):
                assert lb.stacked[0] is la.stacked[0]
        assert any(not np.array_equal(r.solved[0].expressions["com_state"].m, first.expressions["com_state"].m)
                   for r in rs[1:])


def test_a_long_horizons_plan_is_the_rollout_of_its_cop():
    """Rolling the LIPM (1.21) out from the state under the planned CoP gives the predicted
    CoM state, to the rounding that the unstable mode amplifies (ε e^{ω t})."""
    _, records, _ = _long()
    for r in records:
        step, solution = r.solved
        predicted = step.expressions["com_state"].value(solution.chi).reshape(-1, 6)
        assert r.plan()["com"] == pytest.approx(predicted[:, [0, 3]], abs=1e-15)
        z, c, t = r.plan()["cop"], r.state.cstate, 0.0
        for k, iv in enumerate(r.preview.intervals):
            c = cop_position_model(iv.T, step.omega).A @ c + cop_position_model(iv.T, step.omega).B @ z[k]
            t += iv.T
            assert np.max(np.abs(c - predicted[k])) <= 1e-14 * math.exp(step.omega * t)


def test_every_hot_start_gives_the_same_long_walk():
    _, base, _ = _long()
    _, cold, status = _long("controller.solver.hot_start=none")
    assert status is Status.OPTIMAL
    assert np.max(np.abs(trajectory(cold) - trajectory(base))) <= 1e-9


def test_auto_keeps_the_cop_for_the_shipped_horizons():
    w = omega(0.814)
    assert parametrisation("auto", 16, 0.1, w) == "cop" and parametrisation("auto", 64, 0.1, w) == "dcm"
    assert parametrisation("cop", 64, 0.1, w) == "cop" and parametrisation("dcm", 16, 0.1, w) == "dcm"
    s = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml", [])
    assert type(s.model()).__name__ == "WalkingModel"
    s = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml", [DCM])
    assert isinstance(s.model(), DcmWalkingModel)


def test_the_dcm_needs_the_cop_control():
    with pytest.raises(SpecError, match="parametrisation dcm needs control cop_position"):
        load_scenario(specs_dir() / "wpg03" / "leader.yaml", [DCM])


def test_a_held_layout_repeats_the_last_period():
    old = np.arange(1.0, 9.0)
    assert shift_rows(old, Layout(INTERVAL_HOLD, 2), 8).tolist() == [3, 4, 5, 6, 7, 8, 7, 8]
    assert shift_rows(old, Layout(INTERVAL_HOLD, 2), 10).tolist() == [3, 4, 5, 6, 7, 8, 7, 8, 7, 8]
    assert shift_rows(old, Layout(INTERVAL_HOLD, 2), 4).tolist() == [3, 4, 5, 6]


@pytest.mark.parametrize("controller, plant", [("dcm", "cop"), ("cop", "dcm")])
def test_a_plant_of_the_other_parametrisation_records_the_same_push_recovery(controller, plant):
    """The plant records the controller's step in the spec's variables whichever model it is."""
    path = specs_dir() / "wpg04" / "push_recovery.yaml"
    base, _ = collect(load_scenario(path))
    mixed, status = collect(load_scenario(path, [f"controller.model.parametrisation={controller}",
                                                 f"plant={{controller.model.parametrisation: {plant}}}"]))
    assert status is Status.OPTIMAL and len(mixed) == len(base)
    assert np.max(np.abs(trajectory(mixed) - trajectory(base))) <= 1e-11
    for a, b in zip(base, mixed):
        assert b.solution.chi == pytest.approx(a.solution.chi, abs=1e-11)


@pytest.mark.parametrize("backend", ["proxsuite", "piqp"])
def test_other_backends_give_the_same_long_walk(backend):
    """A well-conditioned problem: solvers of other kinds (augmented Lagrangian, interior
    point) agree with DAQP at N = 64 (measured: 7e-14, 2e-12)."""
    _, base, _ = _long()
    _, other, status = _long(f"controller.solver.backend={backend}")
    assert status is Status.OPTIMAL and all(not r.solution.warnings for r in other)
    assert np.max(np.abs(trajectory(other) - trajectory(base))) <= 1e-9


@pytest.mark.parametrize("parametrisation", ["dcm", "cop"])
def test_the_plans_start_is_its_first_rows_to_the_bit(parametrisation):
    """What the advance applies (:meth:`StepRecord.plan_start`: the DCM plan makes it from its
    matrices' first rows, before any part of the plan is made) is row 0 of the plan's CoP and
    footsteps made whole afterwards, to the bit; and the next state's CoP is that CoP."""
    _, _, records, _ = run("walk_forward", f"controller.model.parametrisation={parametrisation}")
    for r, after in zip(records, records[1:]):
        r._plan = r.solved[0].plan(r.solved[1].chi) if parametrisation == "dcm" else None  # a plan none of whose parts is made
        cop, footstep = r.plan_start()
        plan = r.plan()
        assert np.array_equal(cop, plan["cop"][0]) and np.array_equal(after.cop, cop)
        if len(plan["footsteps"]):
            assert np.array_equal(footstep, plan["footsteps"][0])
        else:
            assert footstep is None
        assert r.plan_start()[0] is not None and np.array_equal(r.plan_start()[0], cop)  # once the parts are made


def test_the_dcm_plans_cop_is_the_dense_product():
    """The plan's CoP (made from ``U_0``'s columns, and at the first interval from floats) is
    ``U_d D + U_0 Ĉ_0ᵀ`` of :class:`DcmAxis` computed densely, to rounding; ``z_1`` depends
    on ``d_1`` alone among the variables (what :meth:`Plan.start` uses)."""
    _, records, _ = _long()
    for r in records:
        step, solution = r.solved
        ax = dcm_axis(tuple(iv.T_ms for iv in step.preview.intervals), step.omega)
        assert np.all(ax.cop_d[0, 1:] == 0.0)
        N = step.N
        dense = ax.cop_d @ solution.chi[:2 * N].reshape(N, 2) + ax.cop_0 @ step.chi0.reshape(2, 3).T
        fresh = step.plan(solution.chi)
        start, _ = fresh.start()
        assert np.max(np.abs(fresh["cop"] - dense)) <= 1e-15 * (1 + np.max(np.abs(dense)))
        assert np.array_equal(start, fresh["cop"][0])


def test_a_dcm_record_makes_its_spec_step_and_solution_when_read():
    """A DCM step's record (:class:`dcm.DcmRecord`) holds the solver's step and solution; its
    step and solution in the spec's variables are made when first read (a run without a log
    makes neither) and are those :meth:`DcmStep.public` and :meth:`DcmStep.public_solution`
    make: the same public step, the same ``chi``, objectives and active set; the advance and
    the monitor read the solver's preview and references, the public step's objects."""
    _, records, _ = _long()
    assert all(isinstance(r, dcm.DcmRecord) for r in records)
    fresh = [r for r in records if r.__dict__["solution"] is None and r.__dict__["program_step"] is None]
    assert len(fresh) == len(records)  # nothing in the loop read them
    for r in records:
        step, solution = r.solved
        assert r.preview is step.preview and r.references is step.references
        public = r.program_step
        assert public is step.public() and r.program_step is public
        assert public.preview is step.preview and public.references is step.references
        eager = step.public_solution(solution)
        lazy = r.solution
        assert r.solution is lazy and lazy.solved is solution
        assert np.array_equal(lazy.chi, eager.chi) and lazy.objectives == eager.objectives
        assert lazy.active_set == eager.active_set and lazy.status is eager.status
        assert np.array_equal(lazy.chi, step.to_cop(solution.chi))
