"""Weights far apart inside one level: the small-weight directions must still be solved
exactly (no regularisation bias), on every backend and for both methods."""

import numpy as np
import pytest

from humoto_cli import Hierarchy, Task
from humoto_cli.solvers import BACKEND_NAMES, Solver


@pytest.mark.parametrize("backend", BACKEND_NAMES)
@pytest.mark.parametrize("method", ["lexicographic", "qp"])
@pytest.mark.parametrize("heavy,light", [(1e4, 1e-4), (1e6, 1e-6), (1e3, 1e-9)])
def test_weight_ratios_up_to_1e12(backend, method, heavy, light):
    # level 2: heavy (x0 - 1)^2 + light ((x0 - 3)^2 + (x1 - 4)^2)
    # closed form: x0 = (heavy + 3 light) / (heavy + light), x1 = 4 (decoupled, only light sees it)
    free = Task("free", [[1.0, 1.0]], -np.inf, 10.0)
    h = Hierarchy.build({"x": 2}, [[free], [(Task.equality("heavy", [[1.0, 0.0]], 1.0), heavy),
                                            (Task.equality("light", np.eye(2), [3.0, 4.0]), light)]])
    s = Solver(method, backend).solve(h)
    assert s.status.value == "optimal", s.message
    np.testing.assert_allclose(s.chi, [(heavy + 3 * light) / (heavy + light), 4.0], rtol=1e-12, atol=1e-12)
