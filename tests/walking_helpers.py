"""Running shipped walking scenarios once per test session (results are cached)."""

from functools import lru_cache

import numpy as np

from humoto_cli.paths import specs_dir
from humoto_cli.families import load_scenario
from humoto_cli.families.walking.feet import FootParameters
from humoto_cli.families.walking.preview_horizon import WalkReferences, preview_horizon
from humoto_cli.families.walking.stance_fsm import StanceFSM
from humoto_cli.sim.loop import Collect, run as run_loop

SCENARIOS = ["walk_forward", "walk_in_place", "stand_still", "stand_lean_forward", "fixed_footsteps", "rotating_feet",
             "hrp4_walk_in_place", "terminal_constraint", "terminal_constraint_3_levels", "long_walk", "turn"]


def scenario_path(name: str):
    return specs_dir() / "wpg04" / f"{name}.yaml"


@lru_cache(maxsize=None)
def run(name: str, *overrides: str):
    """(scenario, the record of the state after the run, records, status)."""
    s = load_scenario(scenario_path(name), list(overrides))
    keep = Collect()
    status = run_loop(s, [keep]).status
    return s, keep.last, keep.records, status


def trajectory(records) -> np.ndarray:
    """CoM state and commanded CoP of every step, one row per step."""
    return np.array([np.concatenate([r.state.cstate, r.cop]) for r in records])


#: the references of :func:`turning_horizons` (walk, first and last stance velocities, m/s)
TURNING_REFS = WalkReferences(np.array([0.1, 0.05]), np.array([0.1, 0.0]), np.zeros(2))


def turning_horizons(timing, tds_sampling_ms: int, shift_ms: int, shifts: int) -> list:
    """The horizons (N = 16 intervals of T = 100 ms, TDS intervals of ``tds_sampling_ms``) of
    a walk of gait ``timing`` turning by 0.2 rad a step from feet at yaws 0.3 and 0.1, every
    ``shift_ms`` for at most ``shifts`` horizons, until the walk is over."""
    fsm = StanceFSM(timing)
    out = []
    for _ in range(shifts):
        p = preview_horizon(fsm, FootParameters(), 0.3, 0.1, TURNING_REFS, 0.2, 16, 100, tds_sampling_ms)
        if p is None:
            break
        out.append(p)
        fsm.shift_time(shift_ms)
    return out
