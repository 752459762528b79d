# The leader (3.6.1): trajectory tracking (3.50) g_b (ċ_ref - ċ) + g_k (c_ref - c) with the
# reference path the integrated velocity reference (g_b = 1 s⁻¹·s, g_k = 2 s⁻¹; no
# acceleration term: the reference velocity is piece-wise constant), and the wrench the robot
# applies through the object as a decision variable (3.52-3.53), bounded (3.55) like the
# original's ±2 and minimised (3.56) with the original's gain 0.0707 (weight 5e-3).  The
# partner's wrench (the scenario's) is measured and predicted constant on top of it.
kind: mpc
extends: controller.yaml
name: wpg03_leader
model: {type: point_mass, control: com_jerk, wrench: decision, prediction: constant}
gait: {steps: 10}
tasks:
  wrench_bounds: {expression: wrench_decided, lower: -2.0, upper: 2.0}
  trajectory: {expression: "com_velocity_error + 2.0 * com_position_error", track: 0.0, gain: 0.707106781186548}
  wrench: {expression: wrench_decided, track: 0.0, gain: 0.0707106781186548}
hierarchy:
  - [footstep_bounds, cop_bounds, wrench_bounds]
  - [com_jerk, cop_position, trajectory, wrench]
