"""Results say what they are: ``optimal`` only with a certificate, the reason otherwise,
widenings and weight ratios beyond double precision as warnings, backend statuses in words,
time limits hit inside a backend call."""

import dataclasses
import gc
import json

import numpy as np
import pytest

from cli_helpers import hmt, write
from humoto_cli import Hierarchy, Task
from humoto_cli.solvers import BACKEND_NAMES, Solver, Tolerances
from humoto_cli.solvers.backends.base import Backend
from humoto_cli.solvers.qp import QPResult
from humoto_cli.core.hierarchy import Status
from random_hierarchies import random_hierarchy
from reference import lexicographic_mismatch
from reference_cache import reference_b
from test_hot_start_and_limits import boxed_least_squares


class ReportsUnconstrained(Backend):
    """A backend that calls the unconstrained minimiser of every QP optimal.  On a
    least-squares level under a box it violates the box, and every feasible working set the
    polish reaches is worse than it: no certificate can be had."""

    name = "reports-unconstrained"

    def solve(self, qp, **_):
        return QPResult(np.linalg.lstsq(qp.H, -qp.g, rcond=None)[0], Status.OPTIMAL, 1)


def test_an_answer_without_certificate_is_not_optimal():
    h = boxed_least_squares()
    s = Solver("lexicographic", ReportsUnconstrained()).solve(h)
    good = Solver("lexicographic", "daqp").solve(h)
    assert good.certified and good.status.value == "optimal"
    assert s.status.value == "uncertified" and not s.certified
    assert s.uncertified_reason.startswith("level 2: no KKT certificate")
    assert s.objectives[0] > 1e-3  # it really is not the lexicographic optimum: the box is violated
    out = s.to_json()
    assert out["status"] == "uncertified"
    assert out["solver"]["certified"] is False and out["solver"]["uncertified_reason"] == s.uncertified_reason
    assert good.to_json()["solver"]["certified"] is True and "uncertified_reason" not in good.to_json()["solver"]


def test_the_cli_warns_and_exits_3_on_an_uncertified_answer(tmp_path, monkeypatch):
    import humoto_cli.solvers as solvers

    monkeypatch.setattr(solvers, "make_backend", lambda *a, **k: ReportsUnconstrained())
    n = 40
    rng = np.random.default_rng(3)
    A, b = rng.standard_normal((n, n)), 5 * rng.standard_normal(n)
    spec = (f"kind: problem\nvariables: {{x: {n}}}\ntasks:\n  box: {{bounds: {{variable: x, lower: -1, upper: 1}}}}\n"
            f"  ls: {{terms: {{x: {json.dumps(A.tolist())}}}, equals: {json.dumps(b.tolist())}}}\nhierarchy: [[box], [ls]]\n")
    r = hmt("solve", str(write(tmp_path, spec)), "--json")
    assert r.exit_code == 3
    assert json.loads(r.stdout)["solver"]["certified"] is False
    assert "not solved: status uncertified: level 2: no KKT certificate" in r.stderr


def test_a_widening_is_reported_with_its_size():
    """quadprog needs the retained rows widened on a few random hierarchies (a degenerate
    vertex): the answer is still the reference's, and says so."""
    widened = []
    for seed in (16, 50, 72, 76, 93, 209, 215):
        s = Solver("lexicographic", "quadprog").solve(random_hierarchy(seed))
        if s.widening:
            widened.append(seed)
            assert s.status.value == "optimal"
            assert s.widening == Tolerances().widening
            assert any("widened by 1e-10" in w for w in s.warnings)
            assert s.to_json()["solver"]["widening"] == s.widening
            ref = reference_b(seed)
            assert ref is not None and lexicographic_mismatch(s.objectives, list(ref)) is None
    assert widened  # the case occurs (seeds found on 300 random hierarchies)
    clean = Solver("lexicographic", "daqp").solve(random_hierarchy(16))
    assert clean.widening == 0.0 and clean.warnings == []


def weighted(heavy: float, light: float) -> Hierarchy:
    """Level 2: heavy (x0 - 1)^2 + light ((x0 - 3)^2 + (x1 - 4)^2); closed form
    x0 = (heavy + 3 light) / (heavy + light), x1 = 4 (only the light task sees x1)."""
    free = Task("free", [[1.0, 1.0]], -np.inf, 10.0)
    return Hierarchy.build({"x": 2}, [[free], [(Task.equality("heavy", [[1.0, 0.0]], 1.0), heavy),
                                              (Task.equality("light", np.eye(2), [3.0, 4.0]), light)]])


@pytest.mark.parametrize("method", ["lexicographic", "qp"])
def test_weight_ratios_beyond_double_precision_warn(method):
    for heavy, light in ((1e4, 1e-4), (1e6, 1e-6)):  # 1e8, 1e12: resolved, exact, no warning
        s = Solver(method, "daqp").solve(weighted(heavy, light))
        assert s.warnings == []
        np.testing.assert_allclose(s.chi, [(heavy + 3 * light) / (heavy + light), 4.0], rtol=1e-12)
    # 1e14: the light direction is below the rounding of the heavy gradient
    wrong = []
    for backend in BACKEND_NAMES:
        s = Solver(method, backend).solve(weighted(1e7, 1e-7))
        assert len(s.warnings) == 1 and s.warnings[0].startswith("level 2: its weights (w |row|^2) span 1.0e+14")
        wrong.append(abs(s.chi[1] - 4.0) > 1e-3)
    assert any(wrong)  # the warning is warranted: some backend's answer is wrong
    # the threshold is the Tolerances' one
    s = Solver(method, "daqp", tolerances=Tolerances(weight_ratio=1e6)).solve(weighted(1e4, 1e-4))
    assert len(s.warnings) == 1


def test_a_level_whose_rows_all_hold_needs_no_warning():
    """Weights only matter where rows conflict: a satisfiable level with rows of very
    different scale gets no warning."""
    rows = Task("rows", [[1e-8, 0.0], [0.0, 1e8]], [-1.0, -1.0], [1.0, 1.0])
    h = Hierarchy.build({"x": 2}, [[rows], [Task.equality("reg", np.eye(2), [0.5, 0.0])]])
    s = Solver("lexicographic", "daqp").solve(h)
    assert s.certified and s.warnings == []


def test_tolerances_are_one_frozen_documented_object():
    t = Tolerances()
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.pin = 1.0
    for f in dataclasses.fields(Tolerances):
        assert f.default > 0
    assert Tolerances.__doc__ is not None


def test_daqp_exit_flags_are_words(tmp_path):
    from humoto_cli.solvers.backends.daqp_backend import exitflag_words

    assert exitflag_words(-4) == "iteration limit reached (exitflag -4)"
    assert exitflag_words(-7) == "time limit reached (exitflag -7)"
    assert exitflag_words(-99) == "unknown exit (exitflag -99)"
    r = hmt("solve", "problems/two_level", "--max-iterations", "1")
    assert r.exit_code == 3
    assert "not solved: status max_iterations: daqp: iteration limit reached (exitflag -4)" in r.stderr


def polytope(n: int = 300, m: int = 900, seed: int = 5) -> Hierarchy:
    """Level 1: 900 random rows |G x| <= 1 (they hold at the start, x = 0: no QP; adopting
    them as retained rows takes 2-12 ms); level 2: x near a far target, whose optimum has
    hundreds of active rows (DAQP: ~1000 iterations, ~200 ms; Clarabel and OSQP: longer)."""
    rng = np.random.default_rng(seed)
    G = rng.standard_normal((m, n))
    return Hierarchy.build({"x": n}, [[Task("rows", G, -1.0, 1.0)], [Task.equality("target", np.eye(n), 10 * rng.standard_normal(n))]])


@pytest.mark.parametrize("backend,words", [("daqp", "daqp: time limit reached (exitflag -7)"),
                                           ("clarabel", "clarabel: time limit reached"),
                                           ("qpsolvers:osqp", "qpsolvers:osqp: run time limit reached")])
def test_a_time_limit_hit_inside_a_backend_call(backend, words):
    """With 30 ms for the whole solve, the limit runs out inside level 2's backend call:
    status time_limit, the backend's words, the point after level 1 (the start), and a
    warning when the backend overran the limit (Clarabel and OSQP check it only after
    their setup)."""
    limit, h, solver = 0.03, polytope(), Solver("lexicographic", backend)
    gc.collect()  # a full collection (~30 ms after the suite's allocations) must not fall before level 2
    gc.disable()
    try:
        s = solver.solve(h, time_limit=limit)
    finally:
        gc.enable()
    assert s.status.value == "time_limit" and not s.certified
    assert s.message == f"level 2: {words}"
    assert s.objectives[0] == 0.0
    np.testing.assert_array_equal(s.chi, np.zeros(300))
    overran = [w for w in s.warnings if "beyond its time limit" in w]
    assert bool(overran) == (s.time_s > limit)


def test_the_cli_prints_warnings_on_stderr(tmp_path):
    spec = ("kind: problem\nvariables: {x: 2}\ntasks:\n  free: {terms: {x: [[1, 1]]}, upper: 10}\n"
            "  heavy: {terms: {x: [[1, 0]]}, equals: 1}\n  light: {terms: {x: [[1, 0], [0, 1]]}, equals: [3, 4]}\n"
            "hierarchy:\n  - [free]\n  - [{task: heavy, weight: 1.0e+7}, {task: light, weight: 1.0e-7}]\n")
    r = hmt("solve", str(write(tmp_path, spec)), "--json")
    out = json.loads(r.stdout)
    assert out["solver"]["warnings"] and out["solver"]["warnings"][0].startswith("level 2: its weights")
    assert f"warning: {out['solver']['warnings'][0]}" in r.stderr.splitlines()
    assert out["status"] == "optimal" and r.exit_code == 0  # certified to rounding: a warning, not a failure
