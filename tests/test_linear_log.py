"""A linear run's log: ``/hmt/state`` carries the states, the controls held and the outputs
by their names (the outputs equal the spec's physics), validates against the shipped JSON
schema, ends with the state after the last step; the viewer and ``hmt plot`` read it."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from humoto_cli.families import load_scenario
from humoto_cli.paths import resolve_spec
from humoto_cli.sim.run import simulate
from humoto_cli.view.plot import write_figure
from humoto_cli.view.runs import load_run

SCHEMAS = Path(__file__).resolve().parents[1] / "schemas"


@pytest.fixture(scope="module")
def mass_spring(tmp_path_factory):
    out = tmp_path_factory.mktemp("log") / "mass_spring.mcap"
    result = simulate(load_scenario(resolve_spec("linear/mass_spring")), out)
    assert result.status.value == "optimal"
    return load_run(out)


def test_outputs_are_the_springs_and_the_net_force(mass_spring):
    """spring_force = -k x and net_force = -k x - c ẋ + F (k = 4 N/m, c = 0.1 N·s/m)."""
    run = mass_spring
    assert run.family == "linear" and run.steps == 121  # 12 s at T_s = 0.1 s, and the state after
    for s in run.states:
        x, v, f = s["states"]["position"][0], s["states"]["velocity"][0], s["controls"]["force"][0]
        assert s["outputs"]["spring_force"][0] == pytest.approx(-4 * x, abs=1e-12)
        assert s["outputs"]["net_force"][0] == pytest.approx(-4 * x - 0.1 * v + f, abs=1e-12)
        assert abs(f) <= 1 + 1e-9


def test_the_last_state_holds_the_last_control_and_has_no_solve(mass_spring):
    last, before = mass_spring.states[-1], mass_spring.states[-2]
    assert "solver" not in last and "solver" in before
    assert last["controls"] == before["controls"] and last["t"] == pytest.approx(12.0)
    assert mass_spring.preview(len(mass_spring.states) - 1) is None


def test_previews_plan_every_signal_over_the_horizon(mass_spring):
    p = mass_spring.preview(0)
    assert p["T"] == 0.2
    assert {k: sorted(v) for k, v in ((k, p[k]) for k in ("states", "controls", "outputs"))} == {
        "states": ["position", "velocity"], "controls": ["force"], "outputs": ["net_force", "spring_force"]}
    assert all(len(rows) == 30 and len(rows[0]) == 1 for kind in ("states", "controls", "outputs") for rows in p[kind].values())
    # the first planned control is the one applied
    assert p["controls"]["force"][0][0] == mass_spring.states[0]["controls"]["force"][0]


def test_states_validate_against_the_shipped_schema(mass_spring):
    schema = json.loads((SCHEMAS / "hmt-linear-state.schema.json").read_text())
    for s in (mass_spring.states[0], mass_spring.states[-1]):
        jsonschema.Draft202012Validator(schema).validate(s)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.Draft202012Validator(schema).validate({**mass_spring.states[0], "extra": 1})


def test_viewer_series_and_plot(mass_spring, tmp_path):
    series = mass_spring.owner.timeseries(mass_spring)
    assert set(series) == {"position (state)", "velocity (state)", "force (control)", "spring_force (output)", "net_force (output)"}
    np.testing.assert_array_equal(series["force (control)"]["force"], [s["controls"]["force"][0] for s in mass_spring.states])
    assert write_figure([mass_spring], tmp_path / "plot.png").stat().st_size > 10_000


def test_a_position_signal_is_drawn_in_3d(tmp_path):
    out = tmp_path / "q.mcap"
    simulate(load_scenario(resolve_spec("linear/quadrotor_hover"), ["duration=1.0"]), out)
    run = load_run(out)
    fam = run.owner
    xy = fam.plane(run)
    np.testing.assert_array_equal(xy, [s["states"]["position"][:2] for s in run.states])
    assert fam.status_text(run.states[0]) == "position (0.00, 0.00, 1.00) m"
    assert list(fam.timeseries(run)["attitude (state)"]) == ["attitude.roll", "attitude.pitch", "attitude.yaw"]
    tf, scene = fam.foxglove_scene(run.states[3], run.preview(3), run.metadata["hmt"])
    assert (tf.translation.x, tf.translation.y, tf.translation.z) == tuple(run.states[3]["states"]["position"])
    plan = next(e for e in scene.entities if e.id == "plan_position").lines[0].points
    assert [p.z for p in plan[1:]] == [row[2] for row in run.preview(3)["states"]["position"]]
