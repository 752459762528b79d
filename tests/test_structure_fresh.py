"""A step pays for the rows that changed (humoto_cli.spec.structure): a step whose leaves
are those of the last step but for some matrices rewrites only the tasks on those, each level
of the others kept as the same read-only object; a step that declares a leaf ``fresh`` is not
kept by identity.  The reference is the hierarchy built task by task with every check."""

import numpy as np
import pytest

from humoto_cli.core.hierarchy import Hierarchy
from humoto_cli.core.task import Level, WeightedTask
from humoto_cli.families import load_scenario
from humoto_cli.mpc.affine import INTERVAL, Affine, Layout
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import collect
from humoto_cli.spec.expressions import evaluate, parse
from humoto_cli.spec.program import Program, StepExpressions, TaskProgram

LAYOUT = Layout(INTERVAL, 1)


def validated(program, step) -> Hierarchy:
    lookup = StepExpressions(step.expressions, program.definitions)
    built = {name: t.rows(step, evaluate(t.expression, lookup)) for name, t in program.tasks.items()}
    return Hierarchy(step.variables, [Level(tuple(WeightedTask(built[n], w) for n, w in lv)) for lv in program.levels])


def same_numbers(h, ref):
    for a, b in zip(h.levels, ref.levels, strict=True):
        for x, y in zip(a.stacked, b.stacked, strict=True):
            assert x.shape == y.shape and np.array_equal(x, y)
            assert not x.flags.writeable


class _Step:
    def __init__(self, expressions, fresh=None):
        self.expressions, self.variables, self.regions, self.references = expressions, {"u": 3}, {}, {}
        if fresh is not None:
            self.fresh = fresh


def _readonly(a):
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@pytest.mark.parametrize("fresh", [None, frozenset({"y"})])
def test_only_the_tasks_on_new_matrices_are_rewritten(fresh):
    tasks = {"a": TaskProgram("a", parse("x + y"), "bounds", 2.0, lower=-1.0, upper=1.0),
             "b": TaskProgram("b", parse("x"), "bounds", 1.0, lower=-1.0),
             "c": TaskProgram("c", parse("-x"), "target", 0.5, target=0.25),
             "d": TaskProgram("d", parse("y"), "target", 1.0, target=0.0)}
    program = Program({}, tasks, [[("b", 1.0), ("a", 1.0)], [("c", 2.0)], [("d", 1.0)]])
    rng = np.random.default_rng(1)
    X = Affine(_readonly(rng.normal(size=(4, 3))), np.zeros(4), LAYOUT)
    levels = None
    for k in range(5):
        Y = Affine(_readonly(rng.normal(size=(4, 3))), _readonly(rng.normal(size=4)), LAYOUT)
        step = _Step({"x": Affine(X.M, _readonly(rng.normal(size=4)), LAYOUT), "y": Y}, fresh)
        h, _ = program.hierarchy(step)
        same_numbers(h, validated(program, step))
        M = [lv.stacked[0] for lv in h.levels]
        if levels is not None:
            assert M[1] is levels[1]  # no task on y: the same rows
            assert M[0] is not levels[0] and M[2] is not levels[2]
            assert np.array_equal(M[0][:4], levels[0][:4])  # b's rows, copied
        levels = M
    assert len(program.structures.shapes) == 1
    assert len(program.structures.kept) == (0 if fresh else 5)
    bad = _Step({"x": step.expressions["x"], "y": Affine(_readonly(np.full((4, 3), np.inf)), np.zeros(4), LAYOUT)}, fresh)
    with pytest.raises(ValueError, match="task 'a': A has non-finite entries"):
        program.hierarchy(bad)
    h, _ = program.hierarchy(step)  # the last good step's structure is still the last
    same_numbers(h, validated(program, step))


def test_pepper_rewrites_the_body_offset_rows_alone():
    """Pepper's body offset turns with the heading: its level is rewritten at every step, the
    objective level keeps its rows; no step is kept by identity."""
    s = load_scenario(specs_dir() / "pepper" / "s_curve.yaml")
    records, status = collect(s, 60)
    assert status.value == "optimal"
    objective = {id(r.hierarchy.levels[1].stacked[0]) for r in records}
    assert len(objective) == 1
    assert len({id(r.hierarchy.levels[0].stacked[0]) for r in records}) == len(records)
    assert not s.program.structures.kept
    for r in records[::7]:
        same_numbers(r.hierarchy, validated(s.program, r.program_step))
