"""Friction: shipped names wherever a spec names another file, titles in `hmt list`,
`NAME.yaml`, `hmt schema`'s directory, `--time-limit 0`, `hmt analyze`'s table, shell
completion, help text, and the distribution's name."""

import json
import os
import pty
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cli_helpers import VALID, hmt, write
from humoto_cli.cli import app
from humoto_cli.paths import schemas_dir, shipped_spec, spec_title, specs_dir

ROOT = Path(__file__).resolve().parent.parent
WALK = (specs_dir() / "wpg04" / "walk_forward.yaml").read_text()


def _steps(r) -> int:
    assert r.exit_code == 0, r.stderr
    return json.loads(r.stdout)["steps"]


def test_controller_robot_and_extends_accept_shipped_names(tmp_path):
    reference = _steps(hmt("simulate", "wpg04/hrp4_walk_in_place", "--json"))
    write(tmp_path, "kind: mpc\nextends: wpg04/controller\nrobot: robots/hrp4\n", "mine.yaml")
    write(tmp_path, "kind: scenario\ncontroller: mine.yaml\nrobot: robots/hrp4.yaml\n"
                    "references: {com_velocity: [0.0, 0.0]}\n", "s.yaml")
    assert _steps(hmt("simulate", str(tmp_path / "s.yaml"), "--json")) == reference
    # and files relative to the spec: a controller next to it extending a copied base
    write(tmp_path, (specs_dir() / "wpg04" / "controller.yaml").read_text().replace("../robots/hrp2.yaml", "robots/hrp4"), "base.yaml")
    write(tmp_path, "kind: mpc\nextends: base.yaml\n", "mine.yaml")
    assert _steps(hmt("simulate", str(tmp_path / "s.yaml"), "--json")) == reference


def test_a_copied_scenario_names_the_shipped_files_it_meant(tmp_path):
    write(tmp_path, WALK, "walk.yaml")
    r = hmt("simulate", str(tmp_path / "walk.yaml"))
    assert r.exit_code == 1 and "walk.yaml:4:13: controller: no such file: controller.yaml" in r.stderr
    assert "shipped: pepper/controller, wpg03/controller, wpg04/controller" in r.stderr
    write(tmp_path, WALK.replace("controller.yaml", "wpg04/controller") + "robot: ../robots/hrp2.yaml\n", "walk.yaml")
    r = hmt("simulate", str(tmp_path / "walk.yaml"))
    assert r.exit_code == 1 and "robot: no such file: ../robots/hrp2.yaml" in r.stderr and "shipped: robots/hrp2" in r.stderr
    write(tmp_path, WALK.replace("controller.yaml", "nowhere.yaml"), "walk.yaml")
    r = hmt("simulate", str(tmp_path / "walk.yaml"))
    assert r.exit_code == 1 and "nor a shipped spec" in r.stderr and "Traceback" not in r.stderr


def test_a_shipped_name_is_not_looked_up_elsewhere(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a file of that name in the current directory is not the spec's
    write(tmp_path, (specs_dir() / "wpg04" / "controller.yaml").read_text(), "controller.yaml")
    (tmp_path / "sub").mkdir()
    write(tmp_path / "sub", WALK, "walk.yaml")
    r = hmt("simulate", "sub/walk.yaml")
    assert r.exit_code == 1 and "no such file: controller.yaml" in r.stderr
    assert (ROOT / "examples" / "two_level_qp.yaml").is_file() and shipped_spec("../examples/two_level_qp") is None


def test_shipped_names_with_yaml_work():
    assert _steps(hmt("simulate", "wpg04/walk_forward.yaml", "--json")) == 74
    assert hmt("solve", "problems/two_level.yaml", "--json").exit_code == 0


def test_list_shows_titles():
    r = CliRunner().invoke(app, ["list"], env={"COLUMNS": "200"})
    assert r.exit_code == 0
    rows = {line.split("│")[1].strip(): line.split("│")[3].strip() for line in r.stdout.splitlines() if line.count("│") == 4}
    assert rows["wpg04/walk_forward"] == "The original's regression test: HRP-2, 7 steps at 0.1 m/s (also during the first stance), Hierarchy00"
    assert rows["problems/two_level"] == "The design.md example as a two-level QP: hard constraints, then a weighted objective"
    assert all(title and title != name for name, title in rows.items() if name != "name"), rows


def test_a_title_field_or_the_first_comment_sentence():
    assert spec_title("# yaml-language-server: $schema=x\n# One. Two.\nkind: problem\n", {}) == "One"
    assert spec_title("# Starts here,\n# ends here. Then more.\n", {}) == "Starts here, ends here"
    assert spec_title("# Ignored.\ntitle: Mine\n", {"title": "Mine"}) == "Mine"
    assert spec_title("# i.e. not the end. The end.\n", {}) == "i.e. not the end"
    long = spec_title("# " + "word " * 50 + "\n", {})
    assert len(long) <= 120 and long.endswith("word…")
    assert spec_title("kind: problem\n", {}) == ""


def test_schema_writes_into_the_current_directory_by_default(tmp_path, monkeypatch):
    shipped = {p.name: p.stat().st_mtime_ns for p in schemas_dir().iterdir()}
    monkeypatch.chdir(tmp_path)
    r = hmt("schema")
    assert r.exit_code == 0 and "wrote schemas/problem.schema.json" in r.stdout
    assert sorted(p.name for p in (tmp_path / "schemas").iterdir()) == sorted(shipped)
    assert {p.name: p.stat().st_mtime_ns for p in schemas_dir().iterdir()} == shipped
    assert hmt("schema", "--check", "--dir", "schemas").exit_code == 0
    assert hmt("schema", "--check").exit_code == 0  # the shipped ones


def test_a_time_limit_of_zero_is_refused_as_in_a_file(tmp_path):
    r = hmt("solve", str(write(tmp_path, VALID)), "--time-limit", "0")
    flat = " ".join(re.sub(r"[│╭╮╰╯─]", " ", r.stderr).split())
    assert r.exit_code == 2 and "--time-limit': must be greater than 0 seconds (as solver.time_limit in a spec)" in flat, flat
    r = hmt("solve", str(write(tmp_path, VALID + "solver: {time_limit: 0}\n")))
    assert r.exit_code == 1 and "solver.time_limit: Input should be greater than 0" in r.stderr
    r = hmt("solve", str(write(tmp_path, VALID)), "--time-limit", "1e-9", "--json")
    assert r.exit_code == 3 and json.loads(r.stdout)["status"] == "time_limit"


def test_analyze_table_fits_80_columns():
    r = CliRunner().invoke(app, ["analyze", "pepper/circle", "--versions", "basic,v1_sparse,v3"], env={"COLUMNS": "80"})
    assert r.exit_code == 0, r.stderr
    lines = r.stdout.splitlines()
    assert all(len(line) <= 80 for line in lines) and "…" not in r.stdout, r.stdout
    rows = [line.split() for line in lines if line.split()[:1] in (["basic"], ["v1_sparse"], ["v3"])]
    assert [row[:3] for row in rows] == [["basic", "optimal", "99"], ["v1_sparse", "optimal", "99"], ["v3", "optimal", "99"]]
    assert all(len(row) == 9 for row in rows)


def test_analyze_shows_progress_on_a_terminal():
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-c", "from humoto_cli.__main__ import main; main()", "analyze", "pepper/line",
                             "--versions", "basic"], env={**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "80"},
                            stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    seen = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the terminal closed
            break
        if not chunk:
            break
        seen += chunk
    os.close(master)
    assert proc.wait(timeout=120) == 0 and b"analyzing 2 model versions" in seen and b"0:00:0" in seen
    assert b"v1_sparse" in proc.stdout.read()


def test_shell_completion_of_shipped_names():
    env = {**os.environ, "PYTHONPATH": str(ROOT), "_HMT_COMPLETE": "complete_bash",
           "COMP_WORDS": "hmt simulate wpg04/walk_f", "COMP_CWORD": "2"}
    r = subprocess.run([sys.executable, "-c", "from humoto_cli.__main__ import main; main()"], env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.split() == ["wpg04/walk_forward"], r.stderr
    assert "--install-completion" in hmt("--help").stdout


@pytest.mark.parametrize("command", [[], ["solve"], ["simulate"], ["analyze"], ["view"], ["plot"], ["list"], ["schema"]])
def test_help_shows_no_python_types(command):
    r = CliRunner().invoke(app, [*command, "--help"], env={"COLUMNS": "120"})
    assert r.exit_code == 0
    assert not re.search(r"<(bool|str|int|float|path|list\[\w+\]|int range|float range)>|\{\w+\}", r.stdout), r.stdout


def test_the_distribution_is_humoto_cli():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["name"] == "humoto-cli" and project["scripts"] == {"hmt": "humoto_cli.__main__:main"}
    texts = [ROOT / "README.md", ROOT / ".ci" / "run", ROOT / "humoto_cli" / "cli.py", ROOT / "humoto_cli" / "view" / "browser.py"]
    offenders = [str(p) for p in texts if re.search(r"""pip install ['"]?hmt\b""", p.read_text())]
    assert offenders == []
