"""Running shipped walking scenarios once per test session (results are cached)."""

from functools import lru_cache

import numpy as np

from humoto_cli.paths import specs_dir
from humoto_cli.families import load_scenario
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
