"""Fuzzing the shipped specs (issue 15, item 7): mutants of every file in ``specs/`` and
``examples/`` (deleted, duplicated and retyped keys; extreme, NaN and infinite numbers; wrong
shapes; random YAML text) are loaded, compiled and, for ``kind: problem``, solved.  Every
outcome is a result or a located error (a :class:`SpecError` whose diagnostics point into a
file, or ``hmt`` exit code 1 or 3 with a message and no traceback), never another exception,
never a hang.  Reproducible (derandomised) and bounded to well under a minute in all.

Scenarios are fuzzed through :func:`humoto_cli.families.load_scenario`: each mutant
changes one of the documents a scenario reads (the scenario, its controller chain or its
robot), and the compiled scenario runs one control step (:data:`RUN_ONE_STEP`).  The crashes
the fuzzer found in the families' spec models and compilers are fixed; they stay as explicit
cases in :data:`FORMER_CRASHES`.
"""

from __future__ import annotations

import contextlib
import copy
import math
import shutil
import signal
import traceback
from datetime import timedelta
from pathlib import Path
from typing import Any, Callable

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cli_helpers import hmt
from humoto_cli.errors import SpecError
from humoto_cli.families import load_documents, load_scenario
from humoto_cli.sim.loop import run as run_loop
from humoto_cli.spec.yaml_loader import load_file

ROOT = Path(__file__).resolve().parent.parent
FILES = sorted(p.relative_to(ROOT) for p in [*ROOT.glob("specs/**/*.yaml"), *ROOT.glob("examples/*.yaml")])


def _kind(relative: Path) -> str | None:
    data = load_file(ROOT / relative).data
    return data.get("kind") if isinstance(data, dict) else None


PROBLEMS = [p for p in FILES if _kind(p) == "problem"]
SCENARIOS = [p for p in FILES if _kind(p) == "scenario"]

#: One control step of a compiled scenario (``None``: scenarios are loaded and compiled only).
RUN_ONE_STEP: Callable[[Any], Any] | None = lambda compiled: run_loop(compiled, [], max_steps=1)

#: Seconds after which an example counts as a hang.
HANG_S = 60.0

#: Reproducible (derandomised, no example database) and bounded: about 15 s for the problems'
#: examples and 10 s for the scenarios' on a developer's machine.
FUZZ = settings(derandomize=True, deadline=timedelta(seconds=30), database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


# -- the tree of copies ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Path:
    """A copy of ``specs/`` and ``examples/`` (relative references between them hold)."""
    root = tmp_path_factory.mktemp("fuzz")
    for folder in ("specs", "examples"):
        shutil.copytree(ROOT / folder, root / folder)
    return root


@contextlib.contextmanager
def mutated(path: Path, text: str):
    """``path`` holds ``text`` inside the block, its own text again after it."""
    original = path.read_bytes()
    try:
        path.write_text(text, encoding="utf-8")
        yield path
    finally:
        path.write_bytes(original)


class Hang(Exception):
    """An example ran longer than :data:`HANG_S`."""


@contextlib.contextmanager
def watchdog(seconds: float = HANG_S):
    def expire(signum, frame):
        raise Hang(f"no outcome after {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# -- mutations -------------------------------------------------------------------------------
EXTREME = [0.0, -0.0, 1e-308, 5e-324, 1e308, -1e308, math.inf, -math.inf, math.nan, 10**20, -(10**20), 2**63, 10**400,
           1e15, -1, 0, 1]
#: Any character a UTF-8 file can hold (no lone surrogates).
CHARACTERS = st.characters(codec="utf-8")
OTHER = [None, True, False, "text", "", 0, -1, 1.5, [], {}, [1, 2], [[1]], {"a": 1}, "<<", "*", "1e-3"]


def paths(node, path: tuple = ()) -> list[tuple]:
    """Every path in a document's data (mapping keys and list indices), the root included."""
    out = [path]
    if isinstance(node, dict):
        for key, value in node.items():
            out += paths(value, path + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            out += paths(value, path + (i,))
    return out


def at(node, path: tuple):
    for part in path:
        node = node[part]
    return node


def replace(data, path: tuple, value):
    """``data`` with the value at ``path`` replaced (the root when ``path`` is empty)."""
    if not path:
        return value
    at(data, path[:-1])[path[-1]] = value
    return data


def delete(data, path: tuple):
    """``data`` without the entry at ``path`` (mapping key or list item)."""
    if path:
        del at(data, path[:-1])[path[-1]]
    return data


def reshape(value, how: int):
    """A wrong shape: wrapped in a list, a list's first item, a list cut or grown by one."""
    if how == 0 or not isinstance(value, list):
        return [value]
    if how == 1:
        return value[0] if value else None
    return value[:-1] if how == 2 else value + value[-1:]


@st.composite
def data_mutant(draw, text: str) -> str:
    """``text`` read, changed at one to three places, written back as YAML."""
    data = yaml.safe_load(text)
    for _ in range(draw(st.integers(1, 3))):
        where = draw(st.sampled_from(paths(data)))
        action = draw(st.sampled_from(["delete", "retype", "extreme", "reshape"]))
        if action == "delete":
            data = delete(data, where)
        elif action == "retype":
            data = replace(data, where, copy.deepcopy(draw(st.sampled_from(OTHER))))  # (mutated later on)
        elif action == "extreme":
            data = replace(data, where, draw(st.sampled_from(EXTREME)))
        else:
            data = replace(data, where, reshape(at(data, where), draw(st.integers(0, 3))))
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


@st.composite
def duplicated_key(draw, text: str) -> str:
    """``text`` with one of its ``key:`` lines written twice."""
    lines = text.splitlines(keepends=True)
    keyed = [i for i, line in enumerate(lines) if ":" in line and not line.lstrip().startswith("#")]
    i = draw(st.sampled_from(keyed))
    return "".join(lines[: i + 1] + [lines[i]] + lines[i + 1:])


@st.composite
def spliced_text(draw, text: str) -> str:
    """``text`` with random characters (YAML's punctuation often) written over a part of it."""
    start = draw(st.integers(0, len(text)))
    end = draw(st.integers(start, min(len(text), start + 20)))
    noise = draw(st.text(alphabet=st.sampled_from(list("[]{}:,-&*!|>'\"#%@`?~ \n\t.0123456789eEaz")) | CHARACTERS,
                         max_size=20))
    return text[:start] + noise + text[end:]


def mutant(text: str):
    """Any of the mutations of ``text``, or random text instead."""
    return st.one_of(data_mutant(text), duplicated_key(text), spliced_text(text), st.text(CHARACTERS, max_size=200))


# -- outcomes --------------------------------------------------------------------------------
def located(exc: SpecError) -> bool:
    """Every diagnostic points at a line of an existing file."""
    return all(d.mark.line >= 1 and Path(d.mark.source).is_file() for d in exc.diagnostics)


def run_scenario(scenario: Path) -> None:
    """Load and compile ``scenario`` (and run one step where :data:`RUN_ONE_STEP` is set)."""
    compiled = load_scenario(scenario)
    if RUN_ONE_STEP is not None:
        RUN_ONE_STEP(compiled)


def scenario_outcome(scenario: Path) -> BaseException | None:
    """``None`` for a result or a located error; the exception otherwise."""
    try:
        with watchdog():
            run_scenario(scenario)
    except SpecError as exc:
        if not located(exc):
            return AssertionError(f"not located: {exc}")
    except Exception as exc:  # noqa: BLE001 - every other exception is the finding
        return exc
    return None


# -- the fuzz tests --------------------------------------------------------------------------
@settings(FUZZ, max_examples=200)
@given(st.data())
def test_problem_mutants_solve_or_are_located(tree, data):
    relative = data.draw(st.sampled_from(PROBLEMS))
    path = tree / relative
    text = data.draw(mutant((ROOT / relative).read_text()))
    with mutated(path, text), watchdog():
        r = hmt("solve", str(path))
    assert r.exception is None or isinstance(r.exception, SystemExit), "".join(traceback.format_exception(r.exception))
    assert r.exit_code in (0, 1, 3), r.output
    if r.exit_code == 1:
        lines = r.stderr.splitlines()
        assert lines and all(line.startswith(f"{path}:") for line in lines), r.stderr


#: Inputs that crashed the families' spec models or compilers before (the exception, file and
#: function it was) -> (scenario, file to change, text replaced, replacement): now each is a
#: result or a located error.
FORMER_CRASHES: dict[tuple[str, str, str], tuple[str, str, str, str]] = {
    # a duration too large for a float: pydantic's validator called math.isfinite on the int
    ("OverflowError", "walking.py", "_whole_ms"):
        ("specs/pepper/s_curve.yaml", "specs/pepper/s_curve.yaml", "{duration: 3.0}", "{duration: 1" + "0" * 400 + "}"),
    # a sampling period that rounds to 0 ms divided by zero
    ("ZeroDivisionError", "pepper_compile.py", "_config"):
        ("specs/pepper/stand.yaml", "specs/pepper/controller.yaml", "T: 0.1}", "T: 1.0e-308}"),
    # a period of 1e308 s overflowed to infinity once in milliseconds (round(inf))
    ("OverflowError", "walking.py", "milliseconds"):
        ("specs/wpg04/stand_lean_forward.yaml", "specs/wpg04/controller.yaml", "T: 0.1}", "T: 1.0e+308}"),
    # a walking period that rounds to 0 ms: integer modulo by zero
    ("ZeroDivisionError", "walking_compile.py", "_config"):
        ("specs/wpg04/stand_lean_forward.yaml", "specs/wpg04/controller.yaml", "T: 0.1}", "T: 1.0e-308}"),
    # the base controller's robot is not a file name: Path / list
    ("TypeError", "documents.py", "load_controller"):
        ("specs/wpg04/terminal_constraint.yaml", "specs/wpg04/controller.yaml", "robot: ../robots/hrp2.yaml", "robot: [1]"),
}


def documents_of(scenario: Path) -> list[Path]:
    """The files that ``scenario`` reads (the scenario, its controller chain, its robot)."""
    return list(load_documents(scenario).files().values())


@settings(FUZZ, max_examples=400)
@given(st.data())
def test_scenario_mutants_compile_or_are_located(tree, data):
    scenario = tree / data.draw(st.sampled_from(SCENARIOS))
    target = data.draw(st.sampled_from(documents_of(scenario)))
    text = data.draw(mutant(target.read_text()))
    with mutated(target, text):
        exc = scenario_outcome(scenario)
    if exc is not None:
        raise exc


@pytest.mark.parametrize("crash", FORMER_CRASHES)
def test_former_crashes_are_results_or_located_errors(tree, crash):
    scenario, changed, old, new = FORMER_CRASHES[crash]
    target = tree / changed
    original = target.read_text()
    assert old in original
    with mutated(target, original.replace(old, new, 1)):
        exc = scenario_outcome(tree / scenario)
    assert exc is None, "".join(traceback.format_exception(exc))
