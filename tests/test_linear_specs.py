"""Linear specs: bad input is reported at the offending value (file:line:column), never as
a traceback; the shipped scenarios compile."""

from __future__ import annotations

from pathlib import Path

import pytest

from humoto_cli.errors import SpecError
from humoto_cli.families import load_scenario
from humoto_cli.paths import resolve_spec

CONTROLLER = """\
kind: mpc
horizon: {N: 5, T: 0.2, T_s: 0.1}
model:
  type: linear
  states: {position: [x, y], velocity: 2}
  controls: {acceleration: [ax, ay]}
  outputs: {speed_x: 1}
  A_c:
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
    - [0, 0, 0, 0]
    - [0, 0, 0, 0]
  B_c:
    - [0, 0]
    - [0, 0]
    - [1, 0]
    - [0, 1]
  C: [[0, 0, 1, 0]]
regions:
  box: {lower: [-1, -1], upper: [1, 1]}
tasks:
  limits: {expression: acceleration, lower: -1.0, upper: 1.0}
  stay: {expression: position, within: box}
  go: {expression: position.x, track: goal}
hierarchy:
  - [limits]
  - [stay, go]
"""
SCENARIO = """\
kind: scenario
controller: controller.yaml
initial_state: {position: [0.5, 0.0]}
references:
  goal: [{at: 0.0, value: [1.0]}, {at: 1.0, value: [0.0]}]
duration: 2.0
"""


def _load(tmp_path: Path, controller: str = CONTROLLER, scenario: str = SCENARIO):
    (tmp_path / "controller.yaml").write_text(controller)
    (tmp_path / "scenario.yaml").write_text(scenario)
    return load_scenario(tmp_path / "scenario.yaml")


def _located(tmp_path: Path, where: str, message: str, **texts) -> None:
    """Loading ``texts`` fails with ``message`` at ``where`` (file:line:column)."""
    with pytest.raises(SpecError) as exc:
        _load(tmp_path, **texts)
    text = str(exc.value)
    assert f"{where}:" in text and message in text, text


def test_the_base_spec_compiles(tmp_path):
    s = _load(tmp_path)
    assert s.family.name == "linear" and s.robot is None


@pytest.mark.parametrize("old, new, where, message", [
    ("    - [0, 0, 0, 1]\n    - [0, 0, 0, 0]", "    - [0, 0, 1]\n    - [0, 0, 0, 0]", "controller.yaml:10:7", "row 1 of A_c has 3 values, expected 4"),
    ("  C: [[0, 0, 1, 0]]", "  C: [[0, 0, 1, 0], [1, 0, 0, 0]]", "controller.yaml:18:3", "C has 2 rows, expected 1"),
    ("    - [0, 1]\n  C:", "    - [0, 1, 0]\n  C:", "controller.yaml:17:7", "row 3 of B_c has 3 values, expected 2"),
    ("    - [0, 0, 0, 0]\n    - [0, 0, 0, 0]\n  B_c", "    - [0, 0, 0, .nan]\n    - [0, 0, 0, 0]\n  B_c", "controller.yaml:11:17",
     "finite number"),
    ("T_s: 0.1}", "T_s: 0.15}", "controller.yaml:2:30", "T = 0.2 s is not a multiple of T_s = 0.15 s"),
    ("{N: 5,", "{N: 100000,", "controller.yaml:2:14", "N = 100000 needs a condensed model of"),
    ("  C: [[0, 0, 1, 0]]\n", "", "controller.yaml:7:3", "outputs need C"),
    ("{position: [x, y], velocity: 2}", "{position: [x, x], velocity: 2}", "controller.yaml:5:22", "repeated component names"),
    ("  outputs: {speed_x: 1}", "  outputs: {position: 1}", "controller.yaml:7:13", "'position' is a name of the states already"),
    ("  A_c:", "  A: [[1]]\n  A_c:", "controller.yaml:8:3", "give either A_c and B_c (continuous) or A and B (discrete)"),
    ("position.x, track", "position.z, track", "controller.yaml:24:3", "no component .z (components: .x, .y)"),
    ("within: box", "within: fence", "controller.yaml:23:40", "unknown region 'fence' (regions: box)"),
    ("track: goal", "track: target", "controller.yaml:24:39", "unknown reference 'target' (references: goal)"),
    ("lower: [-1, -1], upper: [1, 1]", "lower: [-1, 2], upper: [1, 1]", "controller.yaml:20:16", "lower 2 > upper 1 (component 1)"),
])
def test_controller_errors_are_located(tmp_path, old, new, where, message):
    assert old in CONTROLLER
    _located(tmp_path, where, message, controller=CONTROLLER.replace(old, new))


def test_discrete_dynamics_run_at_their_own_period(tmp_path):
    _located(tmp_path, "controller.yaml:2:30", "the control period T_s must equal T",
             controller=CONTROLLER.replace("A_c:", "A:").replace("B_c:", "B:"))


@pytest.mark.parametrize("old, new, where, message", [
    ("{position: [0.5, 0.0]}", "{position: [0.5]}", "scenario.yaml:3:27", "expected 2 values (the size of 'position'), got 1"),
    ("{position: [0.5, 0.0]}", "{place: [0.5, 0.0]}", "scenario.yaml:3:17", "unknown state 'place' (states: position, velocity)"),
    ("{at: 1.0, value: [0.0]}", "{at: 1.0, value: [0.0, 1.0]}", "scenario.yaml:5:52", "expected 1 values (as the first entry), got 2"),
    ("{at: 1.0, value", "{at: 0.0, value", "scenario.yaml:5:40", "at = 0 s does not follow 0 s"),
    ("duration: 2.0", "duration: .inf", "scenario.yaml:6:11", "finite number"),
    ("duration: 2.0", "duration: 2.0\nrobot: r.yaml", "scenario.yaml:7:8", "no such file: r.yaml"),
])
def test_scenario_errors_are_located(tmp_path, old, new, where, message):
    assert old in SCENARIO
    _located(tmp_path, where, message, scenario=SCENARIO.replace(old, new))


def test_a_named_robot_is_refused(tmp_path):
    (tmp_path / "r.yaml").write_text("kind: robot\nname: r\n")
    _located(tmp_path, "scenario.yaml:7:1", "a linear model has no robot", scenario=SCENARIO + "robot: r.yaml\n")


@pytest.mark.parametrize("name", ["double_integrator", "quadrotor_hover", "mass_spring"])
def test_the_shipped_scenarios_compile(name):
    s = load_scenario(resolve_spec(f"linear/{name}"))
    assert s.family.name == "linear" and s.name == name
