"""Backends through the libraries made for it: ``qpsolvers:NAME`` and ``cvxpy:SOLVER`` on the
random hierarchies against the independent reference, their statuses in words, their specs,
and lazy imports."""

import json
import subprocess
import sys

import pytest

from cli_helpers import VALID, hmt, write
from humoto_cli.solvers import Solver, available_backends, backend_name_error
from random_hierarchies import random_hierarchy
from reference import lexicographic_mismatch
from reference_cache import reference_b
from test_hot_start_and_limits import boxed_least_squares
from test_qp_method import two_level

LIBRARY_BACKENDS = ("qpsolvers:highs", "qpsolvers:osqp", "qpsolvers:clarabel", "cvxpy:CLARABEL", "cvxpy:OSQP")


def test_importing_the_solvers_imports_no_modelling_library():
    code = "import sys, humoto_cli.solvers, humoto_cli.spec; print(sorted({'cvxpy', 'qpsolvers'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("backend", LIBRARY_BACKENDS)
def test_library_backends_match_the_reference(backend):
    solver = Solver("lexicographic", backend)
    for seed in range(40):
        s = solver.solve(random_hierarchy(seed))
        assert s.status.value == "optimal", (seed, s.message)
        ref = reference_b(seed)
        if ref is not None:
            assert lexicographic_mismatch(s.objectives, list(ref)) is None, (seed, lexicographic_mismatch(s.objectives, list(ref)))


@pytest.mark.parametrize("backend", ["qpsolvers:highs", "qpsolvers:osqp", "cvxpy:CLARABEL", "cvxpy:SCS"])
def test_method_qp_reports_an_infeasible_level_1(backend):
    for seed in range(5):
        s = Solver("qp", backend).solve(two_level(seed, feasible=False))
        assert s.status.value == "infeasible", (seed, s.message)


@pytest.mark.parametrize("backend,status,words", [
    ("qpsolvers:osqp", "max_iterations", "qpsolvers:osqp: maximum iterations reached"),
    ("qpsolvers:clarabel", "max_iterations", "qpsolvers:clarabel: MaxIterations"),
    ("cvxpy:CLARABEL", "max_iterations", "cvxpy:CLARABEL: user limit"),
    ("cvxpy:OSQP", "max_iterations", "cvxpy:OSQP: user limit"),
])
def test_library_statuses_are_translated(backend, status, words):
    s = Solver("lexicographic", backend).solve(boxed_least_squares(), max_iterations=1)
    assert s.status.value == status and s.message == f"level 2: {words}"


def test_solver_options_reach_the_library():
    """OSQP at a loose tolerance stops earlier than at a tight one (options passed as they are)."""
    h = boxed_least_squares()
    loose = Solver("lexicographic", "qpsolvers:osqp", options={"eps_abs": 1e-2, "eps_rel": 1e-2}).solve(h)
    tight = Solver("lexicographic", "qpsolvers:osqp", options={"eps_abs": 1e-8, "eps_rel": 1e-8}).solve(h)
    assert loose.iterations < tight.iterations
    assert tight.certified and lexicographic_mismatch(tight.objectives, Solver("lexicographic", "daqp").solve(h).objectives) is None


def test_backend_names():
    for ok in ("daqp", "clarabel", "cvxpy", "cvxpy:SCS", "qpsolvers:osqp"):
        assert backend_name_error(ok) is None
    for bad in ("cplex", "qpsolvers", "qpsolvers:", "daqp:x", "cvxpy:"):
        assert "unknown backend" in backend_name_error(bad)
    names = available_backends()
    assert {"daqp", "clarabel", "cvxpy:CLARABEL", "qpsolvers:osqp", "qpsolvers:highs"} <= set(names)


def test_specs_name_library_backends_and_their_options(tmp_path):
    spec = VALID + "solver: {backend: 'qpsolvers:osqp', options: {eps_abs: 1.0e-9, eps_rel: 0.0}}\n"
    r = hmt("solve", str(write(tmp_path, spec)), "--json")
    assert r.exit_code == 0, r.stderr
    ref = json.loads(hmt("solve", str(write(tmp_path, VALID, "ref.yaml")), "--json").stdout)
    out = json.loads(r.stdout)
    assert out["solver"]["backend"] == "qpsolvers:osqp" and out["solver"]["certified"] is True
    assert out["levels"][1]["objective"] == pytest.approx(ref["levels"][1]["objective"], rel=1e-9)
    # options are for library backends only; unknown solvers are not installed
    r = hmt("solve", str(write(tmp_path, VALID + "solver: {backend: daqp, options: {eps: 1}}\n")))
    assert r.exit_code == 1 and "'options' are for the cvxpy and qpsolvers backends, not 'daqp'" in r.stderr
    r = hmt("solve", str(write(tmp_path, VALID)), "--backend", "qpsolvers:nosuch")
    assert r.exit_code == 1 and "qpsolvers has no installed solver 'nosuch'" in r.stderr
    r = hmt("solve", str(write(tmp_path, VALID)), "--backend", "cvxpy:NOSUCH")
    assert r.exit_code == 1 and "cvxpy has no installed solver 'NOSUCH'" in r.stderr


def test_list_shows_library_backends():
    r = hmt("list")
    assert r.exit_code == 0
    listed = " ".join(r.stdout.split()).split("backends installed:")[1].replace(", ", ",").strip().split(",")
    assert {"daqp", "qpsolvers:highs", "cvxpy:CLARABEL"} <= set(listed)
