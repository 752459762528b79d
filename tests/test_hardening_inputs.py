"""Hostile inputs to the YAML layer and to ``kind: problem`` (issue 15, item 2): each one is a
located message (``file:line:column: path: ...``, or ``--set KEY=VALUE: ...`` for an
override) with exit code 1, no traceback, quickly, and nothing written beside the spec."""

import math
import re
import time

import pytest

from cli_helpers import VALID, hmt, write
from humoto_cli.errors import SpecError
from humoto_cli.spec import problem, problem_from_text
from humoto_cli.spec.yaml_loader import MAX_DEPTH, MAX_NODES, MAX_TEXT, load_text

TWO = """\
kind: problem
variables: {x: 2}
tasks:
  t:
    terms: {x: [[1, A01], [0, 1]]}
    equals: [0, B1]
hierarchy:
  - [t]
"""


def two(a01="0", b1="0") -> str:
    """A two-row problem with the entry A[0][1] (line 5, column 21) and the target b[1]
    (line 6, column 17) as given."""
    return TWO.replace("A01", a01).replace("B1", b1)


def refused(tmp_path, text: str, expected: str, seconds: float = 10.0) -> str:
    """Solve ``text`` from a file: exit 1 within ``seconds`` (generous: the machine may be
    shared; what they catch took minutes or never ended), ``expected`` (after the file name)
    on a line of its own, no traceback, and the folder as it was.  Returns stderr."""
    path = write(tmp_path, text)
    before = sorted(p.name for p in tmp_path.iterdir())
    start = time.perf_counter()
    r = hmt("solve", str(path))
    elapsed = time.perf_counter() - start
    assert r.exit_code == 1, r.output
    assert f"{path}:{expected}" in r.stderr.splitlines(), r.stderr
    assert "Traceback" not in r.output and isinstance(r.exception, SystemExit)
    assert elapsed < seconds, f"refused after {elapsed:.1f} s"
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert path.read_text() == text
    return r.stderr


# -- numbers ---------------------------------------------------------------------------------
@pytest.mark.parametrize("value", [".inf", "-.inf", "1e400"])
def test_an_infinite_target_is_located(tmp_path, value):
    refused(tmp_path, two(b1=value), "6:17: tasks.t.equals[1]: an infinite target can never be reached")


def test_an_infinite_coefficient_is_located(tmp_path):
    refused(tmp_path, two(a01=".inf"), "5:21: tasks.t.terms.x[0][1]: an infinite coefficient is not allowed (A must be finite)")


@pytest.mark.parametrize("text,where,shown", [
    (two(a01="1e308"), "5:21: tasks.t.terms.x[0][1]", "1e+308"),
    (two(b1="-1e200"), "6:17: tasks.t.equals[1]", "-1e+200"),
])
def test_a_number_that_overflows_once_squared_is_located(tmp_path, text, where, shown):
    limit = math.sqrt(problem.MAX_SCALED / (2 * 1 * 2))
    err = refused(tmp_path, text, f"{where}: {shown} overflows once squared: a task of 2 rows with weight 1 takes numbers "
                  f"up to {limit:.3g} (2 weight rows x^2 <= 1e+300, humoto_cli.spec.problem.MAX_SCALED)")
    assert err.count("\n") == 1


def test_the_weight_counts_in_the_overflow_limit(tmp_path):
    text = two(a01="1e100").replace("  - [t]", "  - [{task: t, weight: 1e120}]")
    limit = math.sqrt(problem.MAX_SCALED / (2 * 1e120 * 2))
    refused(tmp_path, text, "5:21: tasks.t.terms.x[0][1]: 1e+100 overflows once squared: a task of 2 rows with "
            f"weight 1e+120 takes numbers up to {limit:.3g} (2 weight rows x^2 <= 1e+300, humoto_cli.spec.problem.MAX_SCALED)")


def test_large_but_safe_numbers_solve(tmp_path):
    r = hmt("solve", str(write(tmp_path, two(a01="1e20", b1="1e30"))))
    assert r.exit_code in (0, 3) and "Traceback" not in r.output, r.output


def test_a_terms_task_without_blocks_is_located(tmp_path):
    refused(tmp_path, TWO.replace("{x: [[1, A01], [0, 1]]}", "{}").replace("[0, B1]", "0"),
            "5:5: tasks.t.terms: a 'terms' task needs at least one block (a variable and its rows of A)")


# -- YAML tags -------------------------------------------------------------------------------
@pytest.mark.parametrize("tagged,message", [
    ("!!float abc", "'abc' is not a number, as its tag !!float says"),
    ("!!int 0b11", "'0b11' is not an integer (YAML 1.2: decimal, 0o octal or 0x hexadecimal), as its tag !!int says"),
    ("!!int three", "'three' is not an integer (YAML 1.2: decimal, 0o octal or 0x hexadecimal), as its tag !!int says"),
    ("!!bool yes", "'yes' is not a boolean (true or false), as its tag !!bool says"),
    ("!!null 0", "'0' is not a null (~, null or nothing), as its tag !!null says"),
    ("!!binary aGk=", "unsupported YAML tag 'tag:yaml.org,2002:binary'"),
])
def test_a_tag_that_does_not_fit_its_value_is_located(tmp_path, tagged, message):
    refused(tmp_path, two(b1=tagged), f"6:17: tasks.t.equals[1]: {message}")


def test_tags_that_fit_are_read():
    doc = load_text("a: [!!float 1, !!int 0x1F, !!str 1, !!bool true, !!null ~, ! 2]", "t.yaml")
    assert doc.data == {"a": [1.0, 31, "1", True, None, "2"]}
    assert isinstance(doc.data["a"][0], float)


def test_a_tagged_mapping_is_located(tmp_path):
    refused(tmp_path, VALID.replace("variables:\n", "variables: !!set\n", 1), "3:12: variables: unsupported YAML tag 'tag:yaml.org,2002:set'")


def test_an_integer_too_long_for_python_is_located(tmp_path):
    refused(tmp_path, two(b1="9" * 5000), "6:17: tasks.t.equals[1]: an integer of 5000 digits is too long")


# -- aliases ---------------------------------------------------------------------------------
def test_a_recursive_alias_is_located(tmp_path):
    text = VALID.replace("variables:\n  x: 3\n  y: 2\n", "variables: &a {x: *a}\n")
    refused(tmp_path, text, "3:19: variables.x: recursive alias *a: it stands inside the value it names (&a at line 3, column 12)")


def test_a_recursive_merge_is_located(tmp_path):
    text = VALID.replace("variables:\n  x: 3\n  y: 2\n", "variables: &a {x: 3, y: {<<: *a}}\n")
    refused(tmp_path, text, "3:30: variables.y.<<: recursive alias *a: it stands inside the value it names (&a at line 3, column 12)")


def bomb(levels: int = 9, width: int = 10) -> str:
    """A ``kind: problem`` document whose last anchor expands to ``width ** levels`` values."""
    lines = ["kind: problem", "l0: &l0 [" + ", ".join(["lol"] * width) + "]"]
    lines += [f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * width) + "]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


def test_an_alias_bomb_is_refused_at_once(tmp_path):
    text = bomb()
    assert len(text) < 700
    err = refused(tmp_path, text, "7:20: l5[2]: with its aliases expanded (*l4 here) the document has more than 250,000 "
                  "values, the budget of a spec (humoto_cli.spec.yaml_loader.MAX_NODES)", seconds=5.0)
    assert err.count("\n") == 1


def test_aliases_within_the_budget_are_expanded():
    doc = load_text(bomb(levels=3, width=10), "t.yaml")
    assert len(doc.data["l2"]) == 10 and doc.data["l2"][9] == [["lol"] * 10] * 10
    doc.data["l2"][0][0][0] = "changed"  # an expansion is a copy: the other places keep their values
    assert doc.data["l2"][1][0][0] == "lol" and doc.data["l0"][0] == "lol"


def test_an_alias_nested_too_deep_is_located():
    text = "a: &a " + "[" * 60 + "1" + "]" * 60 + "\nb: " + "[" * 45 + "*a" + "]" * 45 + "\n"
    with pytest.raises(SpecError) as e:
        load_text(text, "t.yaml")
    assert str(e.value) == f"t.yaml:2:49: b{'[0]' * 45}: with alias *a expanded the document is nested more than {MAX_DEPTH} deep (humoto_cli.spec.yaml_loader.MAX_DEPTH)"


def test_an_undefined_alias_is_located(tmp_path):
    refused(tmp_path, two(b1="*nope"), "6:17: tasks.t.equals[1]: undefined alias *nope (no anchor &nope before it)")


def test_merge_keys_take_mappings_only(tmp_path):
    text = VALID.replace("variables:\n  x: 3\n", "base: &b [1]\nvariables:\n  <<: *b\n  x: 3\n")
    refused(tmp_path, text, "5:7: variables: a merge key '<<' takes a mapping or a list of mappings")


def test_merged_keys_keep_their_marks_and_explicit_keys_win():
    doc = load_text("b: &b {x: 1, y: 2}\nc: &c {y: 5, z: 6}\nd:\n  <<: [*b, *c]\n  x: 3\n", "t.yaml")
    assert doc.data["d"] == {"x": 3, "y": 2, "z": 6}
    assert str(doc.mark(("d", "x"))) == "t.yaml:5:3" and str(doc.mark(("d", "y"))) == "t.yaml:1:14"


# -- sizes -----------------------------------------------------------------------------------
BOUNDS_ONLY = """\
kind: problem
variables: {x: SIZE}
tasks:
  b:
    bounds: {variable: x, lower: -1, upper: 1}
hierarchy:
  - [b]
"""


def too_large(stderr: str, where: str) -> None:
    """``stderr`` is one budget error at ``where`` (the estimate's value is the model's)."""
    assert re.fullmatch(re.escape(where) + r" its arrays need about ([0-9.]+ [KMGTPEZY]?i?B|10\^[0-9]+ B), more than the memory "
                        r"budget of 1 GiB \(humoto_cli\.spec\.problem\.MEMORY_BUDGET\)\n", stderr), stderr


@pytest.mark.parametrize("size,shown", [("10000000", "10,000,000"), ("1000000000000", "1,000,000,000,000"),
                                        ("100000000000000000000000000", "~10^26"), ("1" + "0" * 4000, "~10^4000")])
def test_a_huge_variable_is_refused_before_anything_is_allocated(tmp_path, size, shown):
    path = write(tmp_path, BOUNDS_ONLY.replace("SIZE", size))
    start = time.perf_counter()
    r = hmt("solve", str(path))
    assert r.exit_code == 1 and time.perf_counter() - start < 10.0 and isinstance(r.exception, SystemExit)
    too_large(r.stderr, f"{path}:2:16: variables.x: the problem is too large: with 'x' of size {shown}")
    assert [p.name for p in tmp_path.iterdir()] == ["spec.yaml"]


def test_a_size_written_as_a_float_is_located(tmp_path):
    refused(tmp_path, BOUNDS_ONLY.replace("SIZE", "1e26"), "2:16: variables.x: Input should be a valid integer")


def test_many_rows_are_refused_at_the_task(tmp_path):
    rows = ", ".join(["[1]"] * 20000)
    text = f"kind: problem\nvariables: {{x: 1}}\ntasks:\n  t:\n    terms: {{x: [{rows}]}}\n    lower: 0\nhierarchy:\n  - [t]\n"
    r = hmt("solve", str(write(tmp_path, text)))
    assert r.exit_code == 1
    too_large(r.stderr, f"{tmp_path / 'spec.yaml'}:4:3: tasks.t: the problem is too large: with task 't' of 20,000 rows")


def test_the_budget_is_what_decides(monkeypatch):
    spec, _ = problem_from_text(VALID)
    need = problem.estimated_bytes(spec)
    monkeypatch.setattr(problem, "MEMORY_BUDGET", need - 1)
    with pytest.raises(SpecError) as e:
        problem_from_text(VALID, "s.yaml")
    assert "the problem is too large" in str(e.value) and str(e.value).startswith("s.yaml:4:6: variables.x:")
    monkeypatch.setattr(problem, "MEMORY_BUDGET", need)
    problem_from_text(VALID)


def test_a_file_beyond_the_text_budget_is_refused_unread(tmp_path):
    path = tmp_path / "spec.yaml"  # 48 MB: 4 M bounds
    with path.open("w") as f:
        f.write("kind: problem\nvariables: {x: 4000000}\ntasks:\n  b:\n    bounds:\n      variable: x\n      lower: [")
        f.write("-1.0, " * 4_000_000 + "-1]\n      upper: [" + "1.00, " * 4_000_000 + "1]\nhierarchy:\n  - [b]\n")
    assert path.stat().st_size > 48e6
    start = time.perf_counter()
    r = hmt("solve", str(path))
    assert r.exit_code == 1 and time.perf_counter() - start < 5.0
    assert r.stderr == f"{path}:1:1: the file is larger than {MAX_TEXT // 2**20} MiB, the budget of a spec (humoto_cli.spec.yaml_loader.MAX_TEXT)\n"
    assert [p.name for p in tmp_path.iterdir()] == ["spec.yaml"]


def test_a_text_beyond_the_node_budget_is_refused_while_read(tmp_path):
    text = "kind: problem\nvariables: {x: 1}\nzeros: [" + ",".join(["0"] * (MAX_NODES + 10)) + "]\n"
    assert len(text) < MAX_TEXT
    first = MAX_NODES - 9  # the item that is node MAX_NODES + 1 (9 nodes come before the list's items)
    refused(tmp_path, text, f"3:{9 + 2 * first}: zeros[{first}]: the document has more than 250,000 values, "
            "the budget of a spec (humoto_cli.spec.yaml_loader.MAX_NODES)", seconds=30.0)


def test_deep_nesting_is_located(tmp_path):
    text = "kind: problem\nvariables: " + "[" * 200 + "]" * 200 + "\n"
    err = refused(tmp_path, text, f"2:{12 + MAX_DEPTH - 1}: variables{'[0]' * (MAX_DEPTH - 1)}: nested more than "
                  f"{MAX_DEPTH} deep (humoto_cli.spec.yaml_loader.MAX_DEPTH)")
    assert err.count("\n") == 1


def test_a_second_document_is_located(tmp_path):
    refused(tmp_path, VALID + "---\nkind: problem\n", "27:1: expected a single document, found another one ('---')")


# -- overrides -------------------------------------------------------------------------------
@pytest.mark.parametrize("setting,expected", [
    ("tasks.track.equals=[0, .inf]", "--set tasks.track.equals=[0, .inf]: tasks.track.equals[1]: an infinite target can never be reached"),
    ("variables.x=10000000", "--set variables.x=10000000: variables.x: the problem is too large"),
    ("tasks.track.equals=!!float abc", "--set tasks.track.equals=!!float abc: tasks.track.equals: the value: 'abc' is not a number, as its tag !!float says"),
    ("tasks.track.equals=[1, 2", "--set tasks.track.equals=[1, 2: tasks.track.equals: the value: YAML syntax error: did not find expected ',' or ']'"),
    ("tasks.track.equals=&a [*a]", "--set tasks.track.equals=&a [*a]: tasks.track.equals[0]: the value: recursive alias *a"),
    ("hierarchy.-1.0.weight=-1", "--set hierarchy.-1.0.weight=-1: hierarchy[1][0].weight: Input should be greater than 0"),
])
def test_override_errors_name_the_override(tmp_path, setting, expected):
    path = write(tmp_path, VALID)
    r = hmt("solve", str(path), "--set", setting)
    assert r.exit_code == 1 and "Traceback" not in r.output
    assert r.stderr.startswith(expected), r.stderr
    assert ":1:1" not in r.stderr
    assert path.read_text() == VALID and [p.name for p in tmp_path.iterdir()] == ["spec.yaml"]


def test_library_errors_carry_marks():
    with pytest.raises(SpecError) as e:
        problem_from_text(two(b1=".inf"), "mem.yaml")
    (d,) = e.value.diagnostics
    assert (d.mark.source, d.mark.line, d.mark.column, d.path) == ("mem.yaml", 6, 17, "tasks.t.equals[1]")
