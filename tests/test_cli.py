"""``hmt solve`` / ``list`` / ``schema``: outputs and exit codes of design.md."""

import json

import numpy as np
import pytest

from cli_helpers import VALID, hmt, write
from humoto_cli.spec import problem_from_text

INFEASIBLE_QP = VALID.replace("  - [box, limit]\n", "  - [box, limit, both]\n").replace(
    "hierarchy:\n", "  both:\n    terms: {x: [[1, 1, 1], [1, 1, 1]]}\n    lower: [1, -.inf]\n    upper: [.inf, -1]\nhierarchy:\n") + "solver: {method: qp}\n"


def test_json_output_has_the_documented_shape(tmp_path):
    r = hmt("solve", str(write(tmp_path, VALID)), "--json")
    assert r.exit_code == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["status"] == "optimal"
    assert set(out["variables"]) == {"x", "y"} and len(out["variables"]["x"]) == 3
    assert [set(lv["tasks"]) for lv in out["levels"]] == [{"box", "limit"}, {"track", "small"}]
    assert set(out["solver"]) >= {"method", "backend", "time_s", "iterations"}
    assert out["solver"]["method"] == "lexicographic" and out["solver"]["backend"] == "daqp"
    # objective = sum_t w_t ||v_t||^2 at the returned chi, recomputed here from the spec
    x = np.array(out["variables"]["x"])
    track_v = np.array([x[0] - 0.5, x[1] - 2.0])
    small_v = np.array(out["variables"]["y"])
    assert out["levels"][1]["objective"] == pytest.approx(10.0 * track_v @ track_v + small_v @ small_v, rel=1e-12, abs=1e-14)
    assert out["levels"][1]["tasks"]["track"]["violation"] == pytest.approx(track_v.tolist(), abs=1e-12)
    assert out["levels"][1]["tasks"]["track"]["norm"] == pytest.approx(float(np.linalg.norm(track_v)), abs=1e-12)


def test_the_answer_is_the_closed_form(tmp_path):
    # level 1: x0 + x1 + x2 + y0 <= 1, x0, x2 in [-1, 1]; level 2: 10 |(x0-.5, x1-2)|^2 + |y|^2.
    # x2 = -1 and the limit is active: x0 + x1 + y0 = 2.  With its multiplier mu:
    # 20 (x0 - .5) = 20 (x1 - 2) = 2 y0 = -mu  =>  mu = 5/6, x0 = .5 - 1/24, x1 = 2 - 1/24,
    # y0 = -5/12, objective 20/24^2 + 25/144 = 5/24.
    r = hmt("solve", str(write(tmp_path, VALID)), "--json")
    out = json.loads(r.stdout)
    np.testing.assert_allclose(out["variables"]["x"], [0.5 - 1 / 24, 2 - 1 / 24, -1.0], atol=1e-12)
    np.testing.assert_allclose(out["variables"]["y"], [-5 / 12, 0.0], atol=1e-12)
    assert out["levels"][1]["objective"] == pytest.approx(5 / 24, rel=1e-12)


@pytest.mark.parametrize("backend", ["daqp", "proxsuite", "piqp", "quadprog", "clarabel"])
@pytest.mark.parametrize("method", ["lexicographic", "qp"])
def test_method_and_backend_options(tmp_path, method, backend):
    r = hmt("solve", str(write(tmp_path, VALID)), "--json", "--method", method, "--backend", backend)
    assert r.exit_code == 0, r.stderr
    out = json.loads(r.stdout)
    assert (out["solver"]["method"], out["solver"]["backend"]) == (method, backend)
    assert out["levels"][1]["objective"] == pytest.approx(5 / 24, rel=1e-9)


def test_set_overrides_a_value_like_the_file_would(tmp_path):
    r = hmt("solve", str(write(tmp_path, VALID)), "--json", "--set", "tasks.track.equals=[0, 0]",
            "--set", "hierarchy.1.0.weight=2.5e-1")
    out = json.loads(r.stdout)
    # (0, 0) satisfies level 1: every violation vanishes except through y (zero too)
    assert out["levels"][1]["objective"] == pytest.approx(0.0, abs=1e-20)
    spec, _ = problem_from_text(VALID, overrides=["hierarchy.1.0.weight=2.5e-1"])
    assert spec.hierarchy[1][0].weight == 0.25


def test_infeasible_hard_level_exits_3(tmp_path):
    r = hmt("solve", str(write(tmp_path, INFEASIBLE_QP)), "--json")
    assert r.exit_code == 3
    assert json.loads(r.stdout)["status"] == "infeasible"


def test_the_same_problem_lexicographically_is_solved(tmp_path):
    r = hmt("solve", str(write(tmp_path, INFEASIBLE_QP)), "--json", "--method", "lexicographic")
    assert r.exit_code == 0
    assert json.loads(r.stdout)["levels"][0]["objective"] == pytest.approx(2.0, rel=1e-9)


def test_table_output(tmp_path):
    r = hmt("solve", str(write(tmp_path, VALID)))
    assert r.exit_code == 0
    for word in ("example: optimal", "track", "limit", "x = [0.458333, 1.95833, -1]", "method lexicographic, backend daqp"):
        assert word in r.stdout


def test_iteration_limit_exits_3(tmp_path):
    r = hmt("solve", str(write(tmp_path, VALID)), "--json", "--max-iterations", "1")
    assert r.exit_code == 3
    assert json.loads(r.stdout)["status"] == "max_iterations"


def test_shipped_spec_by_name_and_list():
    r = hmt("solve", "problems/two_level", "--json")
    assert r.exit_code == 0, r.stderr
    r = hmt("list")
    assert r.exit_code == 0 and "problems/two_level" in r.stdout and "problem" in r.stdout
    assert "backends installed: daqp, proxsuite, piqp, quadprog, clarabel" in r.stdout


def test_usage_errors_exit_2(tmp_path):
    assert hmt("solve").exit_code == 2
    assert hmt("solev", "x").exit_code == 2
    assert hmt("solve", str(write(tmp_path, VALID)), "--max-iterations", "0").exit_code == 2


def test_version():
    r = hmt("--version")
    assert r.exit_code == 0 and r.stdout.startswith("hmt ")
