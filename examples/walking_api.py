"""Run a walking scenario from Python, steering it with a reference that changes on the fly.

Walk in place for 2 s, then forward at 0.15 m/s, then stop; log to an MCAP file.
Run: python examples/walking_api.py
"""

from dataclasses import replace

import numpy as np

from humoto_cli.families import load_scenario
from humoto_cli.families.walking.preview_horizon import WalkReferences
from humoto_cli.sim.loop import Collect, run
from humoto_cli.sim.run import simulate

scenario = load_scenario("specs/wpg04/walk_forward.yaml", ["controller.gait.steps=10"])


def joystick(t: float) -> WalkReferences:
    """CoM velocity (m/s) in the frame of each stance, as a function of time."""
    v = np.array([0.0, 0.0]) if t < 2.0 else np.array([0.15, 0.0])
    return WalkReferences(com_velocity=v, first_stance_com_velocity=v, last_stance_com_velocity=np.zeros(2))


steered = Collect()  # a sink that keeps every step's record (the loop itself keeps none)
status = run(replace(scenario, references=joystick), [steered]).status
x = np.array([r.state.cstate[0] for r in steered.records])
t = np.array([r.t for r in steered.records])
print(f"{status.value}: {len(steered.records)} steps, CoM x at 2 s: {x[t <= 2.0][-1]:.4f} m, at the end: {x[-1]:.4f} m")
print("feet at the end:", {side: foot.position.round(4).tolist() for side, foot in steered.last.state.feet.items()})

# the same scenario as shipped, logged (see `hmt simulate`); the summary as `--json` prints it
result = simulate(scenario, "walking_api.mcap")
print(result.summary("walk_forward_10_steps")["timing"])
