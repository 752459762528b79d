"""Build a hierarchy in code, solve it, inspect violations, and hot start a second solve.

Run: python examples/python_api.py
"""

import numpy as np

from humoto_cli import Hierarchy, Solver, Task
from humoto_cli.spec import load_problem

# 1. from a spec file
spec, hierarchy = load_problem("examples/two_level_qp.yaml")
solution = Solver(spec.solver.method, spec.solver.backend).solve(hierarchy)
print(solution.status.value, solution.variables, solution.objectives)

# 2. in code: x in R^3, |x_i| <= 1 hard, then x0 + x1 + x2 = 5 (infeasible: best is 3),
#    then x close to (1, 0, 0) among the optima
n = 3
box = Task.bounds("box", n, range(n), -1.0, 1.0)
total = Task.equality("total", np.ones((1, n)), 5.0)
prefer = Task.equality("prefer", np.eye(n), [1.0, 0.0, 0.0])
h = Hierarchy.build({"x": n}, [[box], [total], [(prefer, 0.5)]])
solver = Solver("lexicographic", "daqp")
s = solver.solve(h)
print("chi =", s.chi, "objectives =", s.objectives)
print("violation of 'total':", s.levels[1].tasks["total"].violation)
print("active set:", {k: [a.value for a in v] for k, v in s.active_set.items()})

# 3. hot start the next solve (an MPC loop would shift these first)
s2 = solver.solve(h, guess=s.chi, active_set_guess=s.active_set)
assert np.allclose(s2.chi, s.chi)
