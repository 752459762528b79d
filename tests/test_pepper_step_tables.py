"""What a Pepper control step is made of once compiled: horizons made a chunk of steps at a
time equal the plan's own, the condensed tables give the same step whatever the chunk, and
what does not change from step to step is the same read-only array at every step."""

import numpy as np
import pytest

from humoto_cli.families import load_scenario
from humoto_cli.families.pepper.motion_plan import Horizons, MotionPlan, Segment, row
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import collect

PLAN = MotionPlan([Segment(0.35), Segment(1.0, np.array([0.2, 0.1]), None, 0.5), Segment(0.5, None, np.array([3.0, 1.0]), -1.0),
                   Segment(0.73, np.array([-0.1, 0.0]), None, 0.0), Segment(0.2, np.array([0.3, 0.0]), None, 2.0)],
                  np.array([1.0, 2.0]), 0.25)


@pytest.mark.parametrize("Ts_ms", [100, 30, 7])
def test_a_chunk_of_horizons_is_the_plan_s_horizon_at_each_step(Ts_ms):
    """Steps every T_s across segment boundaries and past the end, each from the heading
    the model reaches by the plan's turns: the chunked horizons are the plan's (the same
    arithmetic: equal to rounding), a heading not foreseen gets its own."""
    N, T = 15, 0.1
    table = Horizons(PLAN, N, T, Ts_ms, chunk=8)
    t_ms, yaw = 0, 0.25
    while t_ms < 3500:
        t = t_ms / 1000
        got = row(*table.horizon(t_ms, yaw), True)
        direct = PLAN.horizon(t, yaw, N, T, rotation=True)
        for a, b in zip(got, direct):
            assert np.allclose(a, b, rtol=0, atol=1e-15), t_ms
        assert np.array_equal(got[0], direct[0]) and np.array_equal(got[3], direct[3])  # θ and ω exactly
        yaw += PLAN.turned(t, t + Ts_ms / 1000)
        t_ms += Ts_ms
    other = row(*table.horizon(t_ms - Ts_ms, yaw + 0.1), True)
    assert np.array_equal(other[0], PLAN.horizon((t_ms - Ts_ms) / 1000, yaw + 0.1, N, T)[0])



@pytest.mark.parametrize("Ts_ms", [100, 7])
def test_a_horizon_s_row_is_the_row_of_its_chunk(Ts_ms):
    """``Horizons.row`` (the model's) gives the numbers of ``row(*Horizons.horizon(...))``,
    foreseen headings and not, and after a refill."""
    N, T = 15, 0.1
    table, other = Horizons(PLAN, N, T, Ts_ms, chunk=8), Horizons(PLAN, N, T, Ts_ms, chunk=8)
    t_ms, yaw = 0, 0.25
    while t_ms < 2000:
        for y in (yaw, yaw + 0.1) if t_ms % (5 * Ts_ms) == 0 else (yaw,):
            got, ref = table.row(t_ms, y), row(*other.horizon(t_ms, y), True)
            assert len(got) == len(ref) == 5
            for a, b in zip(got, ref):
                assert a.shape == b.shape and np.array_equal(a, b), t_ms
        yaw += PLAN.turned(t_ms / 1000, (t_ms + Ts_ms) / 1000)
        t_ms += Ts_ms

def test_what_does_not_change_is_the_same_read_only_array_at_every_step():
    """The matrices of the model's expressions (but the body offset's, which turns with the
    heading), the regions, the variables and their layouts are made once: a step brings only
    numbers (offsets, the body offset's rows, the references)."""
    s = load_scenario(specs_dir() / "pepper" / "s_curve.yaml")
    records, status = collect(s, 40)
    assert status.value == "optimal"
    first, steps = records[0].program_step, [r.program_step for r in records[1:]]
    for name in first.expressions:
        M = first.expressions[name].M
        assert not M.flags.writeable
        same = [st.expressions[name].M is M for st in steps]
        assert all(same) if name != "body_offset" else not any(same), name
    for name, (lo, hi) in first.regions.items():
        assert not lo.flags.writeable and not hi.flags.writeable
        assert all(st.regions[name][0] is lo and st.regions[name][1] is hi for st in steps)
    assert all(st.variables is first.variables and st.layouts is first.layouts for st in steps)
    # the offsets are the state's: a step formed again from a recorded state is that step
    model = s.model()
    model.t_ms, model.k, model.state = 25 * s.config.Ts_ms, 25, records[25].state
    again = model.form()
    for name in first.expressions:
        a, b = again.expressions[name], records[25].program_step.expressions[name]
        assert np.array_equal(a.M, b.M) and np.array_equal(a.m, b.m), name
