"""Every class of bad input: exit code 1 and a message at its file:line:column (design.md)."""

import pytest

from cli_helpers import VALID, hmt, write

CASES = {
    # name: (replace this, with this, expected message line without the file name)
    "duplicate key": ("      variable: x\n", "      variable: x\n      variable: y\n", "10:7: tasks.box.bounds.variable: duplicate key (first at line 9)"),
    "unknown key": ("      upper: 1.0\n", "      upper: 1.0\n      uper: 2\n", "13:7: tasks.box.bounds.uper: unknown field (not allowed here)"),
    "unknown top-level key": ("hierarchy:\n", "priority: 1\nhierarchy:\n", "24:1: priority: unknown field (not allowed here)"),
    "misspelt field": ("kind: problem\n", "kind: problem\nvariables_: {}\n", "2:1: variables_: unknown field (not allowed here)"),
    "missing field": ("variables:\n  x: 3\n  y: 2\n", "", "1:1: missing required field 'variables'"),
    "unknown variable": ("      variable: x\n", "      variable: z\n", "9:17: tasks.box.bounds.variable: unknown variable 'z' (variables: x, y)"),
    "unknown variable in terms": ("      y: [[1, 0]]\n", "      w: [[1, 0]]\n", "19:7: tasks.limit.terms.w: unknown variable 'w' (variables: x, y)"),
    "unknown task": ("  - [{task: track, weight: 10.0}, small]\n", "  - [{task: track, weight: 10.0}, other]\n", "26:35: hierarchy[1][1]: unknown task 'other' (tasks: box, track, limit, small)"),
    "task used twice": ("  - [{task: track, weight: 10.0}, small]\n", "  - [{task: track, weight: 10.0}, box]\n", "26:35: hierarchy[1][1]: task 'box' is used twice (first at hierarchy[0][0])"),
    "empty level": ("  - [box, limit]\n", "  - [box, limit]\n  - []\n", "26:5: hierarchy[1]: empty level: a level needs at least one task"),
    "column count": ("      x: [[1, 1, 1]]\n", "      x: [[1, 1]]\n", "18:7: tasks.limit.terms.x: expected 3 columns ('x' has size 3), got 2"),
    "unequal rows": ("    terms: {x: [[1, 0, 0], [0, 1, 0]]}\n", "    terms: {x: [[1, 0, 0], [0, 1]]}\n", "14:28: tasks.track.terms.x[1]: row 1 has 2 values, row 0 has 3"),
    "row count across variables": ("      y: [[1, 0]]\n", "      y: [[1, 0], [0, 1]]\n", "19:7: tasks.limit.terms.y: has 2 rows, the block of 'x' has 1"),
    "bounds of wrong length": ("    equals: [0.5, 2.0]\n", "    equals: [0.5, 2.0, 3.0]\n", "15:5: tasks.track.equals: expected 2 values (A has 2 rows), got 3"),
    "simple bounds of wrong length": ("      lower: [-1, -1]\n", "      lower: [-1, -1, -1]\n", "11:7: tasks.box.bounds.lower: expected 2 values (2 indices), got 3"),
    "lower > upper": ("      lower: [-1, -1]\n", "      lower: [-1, 5]\n", "11:19: tasks.box.bounds.lower[1]: lower 5 > upper 1 (row 1)"),
    "lower > upper in terms": ("    upper: [1.0]\n", "    upper: [1.0]\n    lower: [2.0]\n", "21:13: tasks.limit.lower[0]: lower 2 > upper 1 (row 0)"),
    "equals with lower": ("    equals: [0.5, 2.0]\n", "    equals: [0.5, 2.0]\n    lower: 0\n", "13:3: tasks.track: 'equals' together with 'lower'/'upper': use one or the other"),
    "NaN in bounds": ("    upper: [1.0]\n", "    upper: [.nan]\n", "20:13: tasks.limit.upper[0]: NaN is not allowed"),
    "NaN in a matrix": ("      x: [[1, 1, 1]]\n", "      x: [[1, .nan, 1]]\n", "18:15: tasks.limit.terms.x[0][1]: NaN is not allowed"),
    "NaN weight": ("weight: 10.0}", "weight: .nan}", "26:28: hierarchy[1][0].weight: Input should be a finite number"),
    "negative weight": ("weight: 10.0}", "weight: -1}", "26:28: hierarchy[1][0].weight: Input should be greater than 0"),
    "no is not false": ("      upper: 1.0\n", "      upper: no\n", "12:14: tasks.box.bounds.upper: expected a number or a list of numbers, got 'no'"),
    "index out of range": ("      indices: [0, 2]\n", "      indices: [0, 3]\n", "10:20: tasks.box.bounds.indices[1]: index 3 is out of range for 'x' of size 3"),
    "bad kind": ("kind: problem\n", "kind: problme\n", "1:7: kind: unknown or missing kind 'problme' (known: problem)"),
    "unknown backend": ("  - [{task: track, weight: 10.0}, small]\n", "  - [{task: track, weight: 10.0}, small]\nsolver: {backend: cplex}\n", "27:19: solver.backend: unknown backend 'cplex' (choose from daqp, proxsuite, piqp, quadprog, clarabel, cvxpy, cvxpy:SOLVER or qpsolvers:SOLVER)"),
    "qp with three levels": ("  - [{task: track, weight: 10.0}, small]\n", "  - [track]\n  - [small]\nsolver: {method: qp}\n", "28:18: solver.method: method 'qp' needs exactly two levels, the hierarchy has 3"),
    "YAML syntax": ("    upper: [1.0]\n", "    upper: [1.0\n", "21:8: YAML syntax error: did not find expected ',' or ']' (while parsing a flow sequence that starts at line 20, column 12)"),
}


@pytest.mark.parametrize("case", CASES)
def test_bad_input_is_located(tmp_path, case):
    old, new, expected = CASES[case]
    assert old in VALID
    path = write(tmp_path, VALID.replace(old, new, 1))
    r = hmt("solve", str(path))
    assert r.exit_code == 1, r.output
    assert f"{path}:{expected}" in r.stderr.splitlines(), r.stderr
    assert "Traceback" not in r.output + r.stderr


def test_the_valid_spec_solves(tmp_path):
    r = hmt("solve", str(write(tmp_path, VALID)))
    assert r.exit_code == 0, r.stderr


def test_several_errors_are_reported_together(tmp_path):
    text = VALID.replace("    equals: [0.5, 2.0]\n", "    equals: [0.5]\n").replace(", small]", ", other]")
    r = hmt("solve", str(write(tmp_path, text)))
    assert r.exit_code == 1
    assert len(r.stderr.strip().splitlines()) == 2


@pytest.mark.parametrize("setting,expected", [
    ("solver.backend=nope", "--set solver.backend=nope: solver.backend: unknown backend 'nope'"),
    ("tasks.track.equals=[1, 2, 3]", "--set tasks.track.equals=[1, 2, 3]: tasks.track.equals: expected 2 values (A has 2 rows), got 3"),
    ("hierarchy.5.0=box", "--set hierarchy.5.0=box: hierarchy.5: no such key or index in the document"),
    ("novalue", "--set novalue: expected dotted.key=value"),
])
def test_bad_overrides_are_located(tmp_path, setting, expected):
    r = hmt("solve", str(write(tmp_path, VALID)), "--set", setting)
    assert r.exit_code == 1
    assert r.stderr.startswith(expected), r.stderr


def test_missing_file(tmp_path):
    r = hmt("solve", str(tmp_path / "nope.yaml"))
    assert r.exit_code == 1
    assert "no such file or shipped spec" in r.stderr


def test_directory_instead_of_a_file(tmp_path):
    r = hmt("solve", str(tmp_path))
    assert r.exit_code == 1
