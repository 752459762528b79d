"""Bad controller and scenario values of the families: located messages, exit 1, nothing
written (issue 15's cases that concern the walking and Pepper models)."""

import pytest

from cli_helpers import hmt


@pytest.mark.parametrize("scenario, overrides, message", [
    ("wpg04/walk_forward", ["controller.horizon.N=1"],
     "--set controller.horizon.N=1"),
    ("wpg04/walk_forward", ["controller.horizon.N=7"],
     "horizon.N: the horizon (N·T = 0.7 s) must cover a single support and the double support after it (0.8 s)"),
    ("wpg04/walk_forward", ["robot.initial_state.com.position=[0,0,0]"],
     "--set robot.initial_state.com.position=[0,0,0]"),
    ("wpg04/walk_forward", ["robot.initial_state.com.position=[0,0,-1]"],
     "initial_state.com.position: the CoM height z = -1.0 m must be positive"),
    ("wpg04/walk_forward", ["controller.expressions.far=com_velocity[1000]", "controller.tasks.com_velocity.expression=far"],
     "tasks.com_velocity: index 1000 out of range: the expression has 32 rows"),
    ("wpg04/walk_forward", ["controller.tasks.com_velocity.expression=com_velocity.z"],
     "tasks.com_velocity: no component .z (components: .x, .y)"),
    ("pepper/line", ["controller.horizon.N=100000"], "horizon.N: N = 100000 needs a condensed model of"),
    ("pepper/line", ["controller.horizon.N=500"], "beyond the budget of 32 MiB: N <= 295"),
    ("wpg04/walk_forward", ["duration=0.05"], "duration: the run would have no control step"),
])
def test_bad_family_values_are_located_errors(tmp_path, scenario, overrides, message):
    out = tmp_path / "run.mcap"
    r = hmt("simulate", scenario, "-o", str(out), *[a for o in overrides for a in ("--set", o)])
    assert r.exit_code == 1, r.stdout + r.stderr
    assert message in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []  # refused before anything was written
