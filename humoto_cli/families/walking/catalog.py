"""What a walking controller (``kind: mpc`` with the point-mass model) offers its tasks: the
model's expressions, regions and references (:mod:`humoto_cli.spec.program` turns the tasks
into a hierarchy).
Simple bounds (the CoP in its support, footsteps) come out as selections of the decision
vector, so the core detects them as simple bounds.
"""

from __future__ import annotations


#: expressions of the model at every step: name -> (rows, meaning); chi = [cop, footsteps]
EXPRESSIONS = {
    "com_state": "CoM state [x ẋ ẍ y ẏ ÿ] at the end of each interval (6N)",
    "com_position": "CoM position [x, y] at the end of each interval (2N, m)",
    "com_velocity": "CoM velocity (2N, m/s)",
    "com_acceleration": "CoM acceleration (2N, m/s²)",
    "cop_local": "CoP at the end of each interval in its support frame = the variable cop (2N, m)",
    "cop": "CoP in the world frame (2N, m)",
    "cop_velocity": "CoP velocity during each interval (2N, m/s)",
    "footsteps_local": "variable footsteps, each in the preceding footstep's frame = the variable footsteps (2M, m)",
    "footsteps": "variable footsteps in the world frame (2M, m)",
    "capture_point_velocity_end": "capture-point velocity ċ + c̈/ω at the end of the horizon (2, m/s)",
}
REGIONS = {
    "cop_support": "CoP bounds of each interval in its support frame (foot or aligned double support)",
    "footstep_region": "bounds of each footstep in the preceding footstep's frame",
    "footstep_fixed": "footsteps fixed: x at the longest step, y at the inner bound (the original's fix_footsteps)",
}
REFERENCES = {"walk_velocity": "the gait's CoM velocity reference of each interval, world frame (2N, m/s)"}


#: WPG v.03 (control com_jerk): chi = [com_jerk, footsteps(, wrench)]
WRENCH_EXPRESSIONS = {
    "com_state": EXPRESSIONS["com_state"],
    "com_position": EXPRESSIONS["com_position"],
    "com_velocity": EXPRESSIONS["com_velocity"],
    "com_acceleration": EXPRESSIONS["com_acceleration"],
    "com_jerk": "CoM jerk of each interval = the variable com_jerk (2N, m/s³)",
    "wrench": "external wrench (n^y, f^x, n^x, f^y) at the end of each interval, on the robot at its CoM: predicted plus decided (4N)",
    "wrench_decided": "model.wrench decision: the part of wrench that is the decision variable (4N), what the robot applies",
    "wrench_force": "the [f^x, f^y] rows of wrench (2N, N)",
    "wrench_torque": "the [n^x, n^y] rows of wrench (2N, N·m)",
    "cop": "CoP in the world frame, with the wrench terms (3.22) (2N, m)",
    "cop_local": "CoP in the frame of each interval's support (3.31) (2N, m)",
    "footsteps_local": EXPRESSIONS["footsteps_local"],
    "footsteps": EXPRESSIONS["footsteps"],
    "com_position_error": "CoM position minus the reference path (the integrated velocity reference) (2N, m)",
    "com_velocity_error": "CoM velocity minus the velocity reference (2N, m/s)",
}
WRENCH_REFERENCES = {**REFERENCES, "com_path": "the reference path: the CoM velocity reference integrated from the start (world, 2N, m)"}
