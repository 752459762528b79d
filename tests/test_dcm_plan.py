"""A DCM step's record (:mod:`humoto_cli.families.walking.dcm`): the world plan made from one
axis's matrices (:meth:`DcmStep.plan`) is the plan of the step's expressions, each part made
when first read, and the solution in the spec's variables, made when first read, is
:meth:`DcmStep.to_cop` of the solver's."""

import numpy as np

from humoto_cli.families import load_scenario
from humoto_cli.families.walking.dcm import Plan, SpecSolution
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import collect


def test_the_plan_and_the_spec_solution_are_the_expressions_values():
    s = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml", ["controller.horizon.N=40"])
    records, _ = collect(s)
    for r in records:
        step, solution = r.solved
        plan = r.plan()
        assert isinstance(plan, Plan) and list(plan) == ["cop", "footsteps", "com"]
        assert "com" not in plan.made  # (the advance reads the CoP and the footsteps; nothing here the CoM)
        assert "com" in plan and "zmp" not in plan and "com" not in plan.made  # (asking whether it has a part makes none)
        e = step.expressions
        for key, name in (("cop", "cop"), ("footsteps", "footsteps"), ("com", "com_position")):
            dense = e[name].value(solution.chi).reshape(-1, 2)
            assert np.abs(plan[key] - dense).max() <= 1e-12 * (1 + np.abs(dense).max())
            assert plan[key] is plan[key]  # made once
        spec = r.solution
        assert isinstance(spec, SpecSolution)
        chi = step.to_cop(solution.chi)
        assert np.array_equal(spec.chi, chi) and spec.chi is spec.chi
        N2 = 2 * step.N
        assert np.array_equal(spec.variables["cop"], chi[:N2]) and np.array_equal(spec.variables["footsteps"], chi[N2:])
        assert spec.status is solution.status and spec.objectives is solution.objectives
