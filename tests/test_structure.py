"""Steps compiled once per structure (humoto_cli.spec.structure): a step of a kept structure
has exactly the hierarchy the tasks build one by one, validated (TaskProgram.rows, Task,
Level, Hierarchy); ill-defined rows are reported at their task as before; the walking
horizons kept by PreviewCache are those made afresh; the hot-start maps move what
shift_rows moves."""

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Activation, Hierarchy
from humoto_cli.core.task import Level, WeightedTask
from humoto_cli.families import load_scenario
from humoto_cli.families.walking.preview_horizon import preview_horizon
from humoto_cli.families.walking.stance_fsm import StanceFSM
from humoto_cli.mpc.affine import FIXED, INTERVAL, STEP, Affine, Layout, shift_rows
from humoto_cli.mpc.shift import shift_active_set, shift_solution
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import collect
from humoto_cli.spec.expressions import evaluate
from humoto_cli.spec.program import StepExpressions
from humoto_cli.spec.structure import KEPT, Structures


def validated(program, step) -> Hierarchy:
    """The hierarchy of ``step`` built task by task with every check (the reference)."""
    lookup = StepExpressions(step.expressions, program.definitions)
    built = {name: t.rows(step, evaluate(t.expression, lookup)) for name, t in program.tasks.items()}
    return Hierarchy(step.variables, [Level(tuple(WeightedTask(built[n], w) for n, w in lv)) for lv in program.levels])


CASES = [("wpg04/walk_forward", []), ("wpg04/terminal_constraint_3_levels", []), ("wpg04/turn", []),
         ("wpg03/leader", []), ("linear/double_integrator", []), ("pepper/s_curve", [])]


@pytest.mark.parametrize("name, overrides", CASES)
def test_a_compiled_step_is_the_hierarchy_of_its_tasks(name, overrides):
    s = load_scenario(specs_dir() / f"{name}.yaml", overrides)
    records, _ = collect(s, max_steps=40)
    for r in records:
        got, layouts = s.program.hierarchy(r.program_step)
        ref = validated(s.program, r.program_step)
        assert got.variables == ref.variables and len(got.levels) == len(ref.levels)
        for a, b in zip(got.levels, ref.levels):
            for x, y in zip(a.stacked, b.stacked):
                assert x.shape == y.shape and np.array_equal(x, y)  # the same numbers, bit for bit
            assert [(e.task.name, e.weight) for e in a.entries] == [(e.task.name, e.weight) for e in b.entries]
            assert a.spans == b.spans
            # a level told it holds equalities (every task a target) holds them, to the bit;
            # one not told compares its rows (the validated level always compares)
            assert a.equalities == b.equalities == bool(np.array_equal(b.stacked[1], b.stacked[2]))
            for e, f in zip(a.entries, b.entries):
                assert np.array_equal(e.task.A, f.task.A) and np.array_equal(e.task.lower, f.task.lower)
                assert np.array_equal(e.task.upper, f.task.upper) and not e.task.lower.flags.writeable
        assert set(layouts) == set(s.program.tasks)


def test_a_walk_compiles_each_structure_once_and_shares_its_rows():
    s = load_scenario(specs_dir() / "wpg04/walk_forward.yaml")
    records, _ = collect(s)
    kept = s.program.structures.kept
    assert 0 < len(kept) < len(records) / 2  # the footstep patterns repeat
    ms = {}
    for r in records:
        h, _ = s.program.hierarchy(r.program_step)
        ms.setdefault(r.preview.shape, set()).add(id(h.levels[1].stacked[0]))
        assert not h.levels[1].stacked[0].flags.writeable
    assert all(len(v) == 1 for v in ms.values())  # one matrix object per shape of the horizon


def test_non_finite_numbers_are_reported_at_their_task():
    s = load_scenario(specs_dir() / "wpg04/walk_forward.yaml")
    records, _ = collect(s, max_steps=5)
    step = records[-1].program_step
    s.program.hierarchy(step)  # kept
    bad = dict(step.references, walk_velocity=np.full_like(step.references["walk_velocity"], np.nan))
    step.references = bad
    with pytest.raises(ValueError, match="task 'com_velocity': bounds contain NaN"):
        s.program.hierarchy(step)
    lo, hi = step.regions["cop_support"]
    step.regions = dict(step.regions, cop_support=(hi, lo))  # lower above upper
    step.references = dict(bad, walk_velocity=np.zeros_like(bad["walk_velocity"]))
    with pytest.raises(ValueError, match="task 'cop_bounds': row 0: lower"):
        s.program.hierarchy(step)


class _Step:
    def __init__(self, M, m):
        self.expressions = {"x": Affine(M, m, Layout(INTERVAL, 1))}
        self.variables, self.layouts, self.regions, self.references = {"u": M.shape[1]}, {}, {}, {}


def test_writeable_matrices_are_compiled_per_step_and_the_kept_are_bounded():
    from humoto_cli.spec.program import Program, TaskProgram
    from humoto_cli.spec.expressions import parse
    program = Program({}, {"t": TaskProgram("t", parse("x"), "bounds", 2.0, lower=-1.0, upper=1.0)}, [[("t", 1.0)]])
    M = np.eye(2)
    h, _ = program.hierarchy(_Step(M, np.zeros(2)))
    assert not program.structures.kept  # a writeable M may change in place: not kept
    np.testing.assert_array_equal(h.levels[0].stacked[1], [-2.0, -2.0])
    steps = []
    for k in range(KEPT + 5):
        A = np.eye(2) * (k + 1)
        A.setflags(write=False)
        steps.append(_Step(A, np.full(2, 0.5)))
        h, _ = program.hierarchy(steps[-1])
        np.testing.assert_array_equal(h.levels[0].stacked[0], 2.0 * A)
        np.testing.assert_array_equal(h.levels[0].stacked[2], [1.0, 1.0])  # 2 (1 - 0.5)
    assert len(program.structures.kept) == KEPT
    assert len(program.structures.shapes) == 1  # compiled once: the other steps restacked it


def test_new_matrices_of_a_known_shape_restack_its_structure():
    """A step whose matrices are new arrays of a shape seen before gets the rows of its own
    matrices (as the task-by-task hierarchy), a non-finite one reported at its task."""
    from humoto_cli.spec.program import Program, TaskProgram
    from humoto_cli.spec.expressions import parse
    tasks = {"t": TaskProgram("t", parse("-(2 * x[0:2]) + x[1:3]"), "bounds", 3.0, lower=-1.0, upper=1.0),
             "u": TaskProgram("u", parse("x.x"), "target", 0.5, target=0.25)}
    program = Program({}, tasks, [[("t", 1.0)], [("u", 2.0)]])
    rng = np.random.default_rng(0)

    def step_of(M, m):
        M.setflags(write=False)
        step = _Step(M, m)
        step.expressions["x"] = Affine(M, m, Layout(INTERVAL, 2, ("x", "y")))
        return step

    for k in range(4):
        step = step_of(rng.normal(size=(4, 3)), rng.normal(size=4))
        h, _ = program.hierarchy(step)
        ref = validated(program, step)
        for a, b in zip(h.levels, ref.levels):
            for x, y in zip(a.stacked, b.stacked):
                np.testing.assert_array_equal(x, y)
    assert len(program.structures.shapes) == 1 and len(program.structures.kept) == 4
    with pytest.raises(ValueError, match="task 't': A has non-finite entries"):
        program.hierarchy(step_of(np.full((4, 3), np.nan), np.zeros(4)))
    assert len(program.structures.shapes) == 1


@pytest.mark.parametrize("overrides", [["controller.gait.steps=9"], ["controller.gait.steps=9", "controller.horizon.N=23"],
                                       ["controller.gait.steps=4", "controller.horizon.N=12"]])
def test_kept_horizons_are_those_made_afresh(overrides):
    """Every step's horizon, kept or made (the steps left capped in the key), is the one
    made afresh from a stance machine that walked the same steps."""
    s = load_scenario(specs_dir() / "wpg04/walk_forward.yaml", overrides)
    cfg = s.config
    records, _ = collect(s)
    fsm = StanceFSM(cfg.timing)
    for r in records:
        fresh = preview_horizon(fsm, cfg.feet, r.state.feet["left"].yaw, r.state.feet["right"].yaw, s.references(r.t),
                                cfg.yaw_increment, cfg.N, cfg.T_ms, cfg.Ttds_ms)
        p = r.preview
        assert [iv.T_ms for iv in p.intervals] == [iv.T_ms for iv in fresh.intervals]
        assert [iv.state for iv in p.intervals] == [iv.state for iv in fresh.intervals]
        assert p.variable_steps == fresh.variable_steps and len(p.states) == len(fresh.states)
        for a, b in zip(p.states, fresh.states):
            assert a.stance == b.stance and a.yaw == b.yaw and np.array_equal(a.velocity, b.velocity)
            for x, y in ((a.cop_bounds, b.cop_bounds), (a.step_bounds, b.step_bounds)):
                assert (x is None) == (y is None) and (x is None or all(map(np.array_equal, x, y)))
        fsm.shift_time(cfg.Ts_ms)


@pytest.mark.parametrize("layout", [Layout(INTERVAL, 2), Layout(STEP, 2), Layout(FIXED, 2), Layout(INTERVAL, 3)])
@pytest.mark.parametrize("old, new", [(6, 6), (6, 4), (6, 8), (0, 4), (4, 0)])
def test_hot_start_maps_move_what_shift_rows_moves(layout, old, new):
    if old % layout.width or new % layout.width:
        pytest.skip("whole periods only")
    chi = np.arange(1.0, old + 1)
    got = shift_solution(chi, {"a": old}, {"a": new, "b": 1}, {"a": layout, "b": Layout()})
    np.testing.assert_array_equal(got, np.concatenate([shift_rows(chi, layout, new), [0.0]]))
    acts = [f"r{i}" for i in range(old)]
    moved = shift_active_set({"t": acts}, {"t": layout}, {"t": new})["t"]
    assert moved == list(shift_rows(np.array(acts, dtype=object), layout, new, fill=Activation.INACTIVE))


def test_a_structure_rejects_what_a_hierarchy_rejects():
    from humoto_cli.spec.program import Program, TaskProgram
    from humoto_cli.spec.expressions import parse
    A = np.eye(2)
    A.setflags(write=False)
    twice = Program({}, {"t": TaskProgram("t", parse("x"), "bounds", 1.0, lower=-1.0)}, [[("t", 1.0)], [("t", 1.0)]])
    with pytest.raises(ValueError, match="used twice"):
        twice.hierarchy(_Step(A, np.zeros(2)))
    step = _Step(A, np.zeros(2))
    step.variables = {"u": 3}
    with pytest.raises(ValueError, match="columns"):
        Program({}, {"t": TaskProgram("t", parse("x"), "bounds", 1.0, lower=-1.0)}, [[("t", 1.0)]]).hierarchy(step)
    assert Structures().kept == {}


def test_a_pickled_program_keeps_no_structure():
    """The keys are object ids of one process: a program sent to a worker starts afresh."""
    import pickle
    s = load_scenario(specs_dir() / "wpg04/walk_forward.yaml")
    collect(s, max_steps=3)
    assert s.program.structures.kept and not pickle.loads(pickle.dumps(s.program)).structures.kept
