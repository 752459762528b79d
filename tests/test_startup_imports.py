"""Start-up imports only what a command needs (issue 13): ``hmt --help`` none of the numerical
stack nor rich, ``hmt --version`` not even typer, a command's ``--help`` no more than typer's
parsing of options needs (pydantic), ``hmt simulate`` and ``hmt solve`` on the default backend
neither scipy, cvxpy nor another backend, rich, a plotting or viewing library, nor another
family's modules.  The console script runs in a fresh process and reports the modules it
holds when the command is done (an assertion on what is imported, not on time:
``benchmarks/bench_startup.py`` times it)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

PROBE = """
import json, os, sys
sys.argv = ["hmt", *json.loads(os.environ["HMT_PROBE_ARGS"])]
code = 0
try:
    from humoto_cli.__main__ import main
    main()
except SystemExit as exc:
    code = exc.code or 0
with open(os.environ["HMT_PROBE_OUT"], "w") as f:
    json.dump({"exit": code, "modules": sorted(sys.modules)}, f)
"""

#: what no command that neither solves nor simulates imports
NUMERICAL = ["numpy", "scipy", "cvxpy", "pydantic", "pydantic_core", "yaml", "mcap", "mcap_protobuf", "google.protobuf",
             "foxglove_schemas_protobuf", "daqp", "proxsuite", "piqp", "clarabel", "quadprog", "qpsolvers",
             "threadpoolctl", "rich", "matplotlib", "viser", "dask", "pandas", "pyarrow"]
#: what a run on the default backend (daqp) never needs; rich only on a terminal
NEVER_IN_A_RUN = ["scipy", "cvxpy", "qpsolvers", "proxsuite", "piqp", "clarabel", "quadprog", "osqp", "highspy",
                  "rich", "matplotlib", "viser", "dask", "distributed", "pandas", "pyarrow", "sympy",
                  "humoto_cli.view", "humoto_cli.sweep", "humoto_cli.schemas"]


def modules_after(tmp_path: Path, *args: str, exit_code: int = 0) -> set[str]:
    """The modules the console script holds after ``hmt ARGS`` (which must exit ``exit_code``)."""
    out = tmp_path / "modules.json"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])),
           "HMT_PROBE_ARGS": json.dumps(list(args)), "HMT_PROBE_OUT": str(out)}
    r = subprocess.run([sys.executable, "-c", PROBE], cwd=tmp_path, env=env, stdin=subprocess.DEVNULL,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    report = json.loads(out.read_text())
    assert report["exit"] == exit_code, r.stderr
    return set(report["modules"])


def held(modules: set[str], packages: list[str]) -> list[str]:
    """The ``packages`` of which ``modules`` holds the package or any of its modules."""
    return [p for p in packages if any(m == p or m.startswith(p + ".") for m in modules)]


CLI_ONLY = ["humoto_cli.__main__", "humoto_cli._version", "humoto_cli.cli", "humoto_cli.errors", "humoto_cli.outputs",
            "humoto_cli.paths", "humoto_cli.signals"]


def ours(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if m.startswith("humoto_cli."))


@pytest.mark.parametrize("args, exit_code", [(["--help"], 0), (["-h"], 0), ([], 2)])
def test_help_imports_none_of_the_numerical_stack(tmp_path, args, exit_code):
    modules = modules_after(tmp_path, *args, exit_code=exit_code)
    assert held(modules, NUMERICAL) == []
    assert ours(modules) == CLI_ONLY


@pytest.mark.parametrize("command", ["solve", "simulate", "analyze", "view", "plot", "sweep", "list", "schema"])
def test_a_commands_help_imports_only_what_typer_parses_with(tmp_path, command):
    """typer coerces its own options' values (--help, --install-completion) with pydantic."""
    modules = modules_after(tmp_path, command, "--help")
    assert held(modules, [m for m in NUMERICAL if m not in ("pydantic", "pydantic_core")]) == []
    assert ours(modules) == CLI_ONLY


def test_the_version_imports_not_even_typer(tmp_path):
    modules = modules_after(tmp_path, "--version")
    assert held(modules, ["typer", "click", *NUMERICAL]) == []
    assert ours(modules) == ["humoto_cli.__main__", "humoto_cli._version", "humoto_cli.signals"]


def test_a_walk_logged_to_mcap_imports_only_what_it_runs(tmp_path):
    modules = modules_after(tmp_path, "simulate", "wpg04/walk_forward", "-o", "x.mcap")
    assert (tmp_path / "x.mcap").is_file()
    assert held(modules, NEVER_IN_A_RUN) == []
    # the registry names the other families (their packages' FAMILY), nothing of them is loaded
    assert [m for m in modules if m.startswith(("humoto_cli.families.pepper.", "humoto_cli.families.linear."))] == []
    assert held(modules, ["numpy", "daqp", "mcap", "foxglove_schemas_protobuf"]) == ["numpy", "daqp", "mcap",
                                                                                      "foxglove_schemas_protobuf"]


def test_a_run_without_a_log_imports_no_log_writer(tmp_path):
    modules = modules_after(tmp_path, "simulate", "wpg04/walk_forward", "--json")
    assert held(modules, NEVER_IN_A_RUN + ["mcap", "mcap_protobuf"]) == []


def test_a_problem_solved_on_daqp_imports_no_other_solver(tmp_path):
    modules = modules_after(tmp_path, "solve", "problems/two_level", "--json")
    assert held(modules, NEVER_IN_A_RUN + ["mcap", "google.protobuf", "humoto_cli.families", "humoto_cli.sim"]) == []
    assert "daqp" in modules
