"""Every example runs and gives its closed-form answer (stated in the example's comments)."""

import json
import runpy
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import hmt

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def solve(name: str, *args: str) -> tuple[int, dict]:
    r = hmt("solve", str(EXAMPLES / name), "--json", *args)
    return r.exit_code, json.loads(r.stdout)


@pytest.mark.parametrize("backend", ["daqp", "proxsuite", "piqp", "quadprog", "clarabel"])
def test_three_levels_with_a_conflicting_middle_level(backend):
    code, out = solve("three_levels_conflict.yaml", "--backend", backend)
    assert code == 0
    np.testing.assert_allclose(out["variables"]["x"], [2.0, -1.0], atol=1e-9)
    assert [lv["objective"] for lv in out["levels"]] == pytest.approx([0.0, 2.0, 1.0], abs=1e-9)


@pytest.mark.parametrize("backend", ["daqp", "proxsuite", "piqp", "quadprog", "clarabel"])
def test_rank_deficient(backend):
    code, out = solve("rank_deficient.yaml", "--backend", backend)
    assert code == 0
    np.testing.assert_allclose(out["variables"]["x"], [0.2, 0.4], atol=1e-9)


@pytest.mark.parametrize("backend", ["daqp", "proxsuite", "piqp", "quadprog", "clarabel"])
def test_infeasible_inequality_on_a_soft_level(backend):
    code, out = solve("infeasible_inequality.yaml", "--backend", backend)
    assert code == 0
    assert out["levels"][1]["objective"] == pytest.approx(2.0, rel=1e-9)
    np.testing.assert_allclose(out["levels"][1]["tasks"]["infeasible"]["violation"], [-1.0, 1.0], atol=1e-9)
    np.testing.assert_allclose(out["variables"]["x"], 0.0, atol=1e-9)


def test_infeasible_inequality_as_a_hard_level_is_infeasible():
    code, out = solve("infeasible_inequality.yaml", "--method", "qp", "--set", "hierarchy=[[bounds, infeasible], [small]]")
    assert code == 3 and out["status"] == "infeasible"


def test_two_level_qp_both_methods_agree():
    _, qp = solve("two_level_qp.yaml")
    _, lex = solve("two_level_qp.yaml", "--method", "lexicographic")
    assert qp["solver"]["method"] == "qp"
    np.testing.assert_allclose(qp["variables"]["x"], lex["variables"]["x"], atol=1e-9)
    # closed form: minimise 10((x0-.5)^2 + (x1-2)^2) + 1e-3 (x2^2 + y0^2 + y1^2) with the limit
    # x0 + x1 + x2 + y0 <= 1 active (the box is not): with its multiplier mu,
    # 20 (x0 - .5) = 20 (x1 - 2) = 2e-3 x2 = 2e-3 y0 = -mu and 2.5 - mu/10 - 1000 mu = 1.
    mu = 1.5 / 1000.1
    np.testing.assert_allclose(qp["variables"]["x"], [0.5 - mu / 20, 2 - mu / 20, -500 * mu], atol=1e-9)
    np.testing.assert_allclose(qp["variables"]["y"], [-500 * mu, 0.0], atol=1e-9)


def test_python_api_example_runs(monkeypatch, capsys):
    monkeypatch.chdir(EXAMPLES.parent)
    runpy.run_path(str(EXAMPLES / "python_api.py"), run_name="__main__")
    assert "chi = [1. 1. 1.]" in capsys.readouterr().out


def test_walking_api_example(tmp_path, monkeypatch, capsys):
    import shutil

    shutil.copytree(EXAMPLES.parent / "specs", tmp_path / "specs")
    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(EXAMPLES / "walking_api.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert out.startswith("optimal: ")
    at_2s, at_end = (float(v.split()[0]) for v in out.split("CoM x at 2 s: ")[1].split(", at the end: "))
    assert abs(at_2s) < 0.01 and at_end > 0.2  # in place first, then forward
    assert (tmp_path / "walking_api.mcap").is_file()


def test_a_controller_variant_in_yaml_only():
    from humoto_cli.sim.loop import collect
    from humoto_cli.families import load_scenario

    s = load_scenario(EXAMPLES / "wpg04_smooth_walk.yaml")
    records, status = collect(s)
    assert status.value == "optimal" and len(records[0].solution.levels) == 3
    for r in records:  # the lateral limit holds wherever the higher level leaves room, else least violated
        vy = r.program_step.expressions["com_velocity"].value(r.solution.chi)[1::2]
        assert r.solution.levels[1].objective == pytest.approx(float(np.sum(np.maximum(np.abs(vy) - 0.05, 0) ** 2)), abs=1e-12)
    r = hmt("simulate", str(EXAMPLES / "wpg04_smooth_walk.yaml"), "--json")
    assert r.exit_code == 0 and json.loads(r.stdout)["steps"] == 74
