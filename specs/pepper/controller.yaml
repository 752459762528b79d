# Pepper's MPC (manual Part III ch.1; Lafaye et al., Humanoids 2014) with the original's
# Hierarchy00 (velocity mode) and default gains.  A task's rows are scaled by its gain, so
# its squared norm is weighted by gain²: base velocity 1 (gain 1), base and body jerk 5e-4
# (gain 0.02236), CoP centring 0.5 (gain 0.7071).
# Choose the control parametrisation with model.version: basic | v1 | v1_sparse | v2 | v3.
kind: mpc
name: pepper
robot: ../robots/pepper.yaml
horizon: {N: 15, T: 0.1}                 # T_s (control period) defaults to T
model: {type: two_point_mass, version: v1_sparse}
tasks:
  base_velocity_bounds: {expression: base_velocity, within: base_velocity_limits}
  body_position_bounds: {expression: body_offset, within: body_offset_limits}
  cop_bounds: {expression: cop_offset, within: cop_support}
  base_acceleration_bounds: {expression: base_acceleration, within: base_acceleration_limits}
  base_velocity: {expression: base_velocity, track: base_velocity_ref, gain: 1.0}
  base_jerk: {expression: base_jerk, track: 0.0, gain: 0.0223606797749979}
  body_jerk: {expression: body_jerk, track: 0.0, gain: 0.0223606797749979}
  cop_centering: {expression: cop_offset, track: 0.0, gain: 0.707106781186548}
hierarchy:
  - [base_velocity_bounds, body_position_bounds, cop_bounds, base_acceleration_bounds]
  - [base_velocity, base_jerk, body_jerk, cop_centering]
# hot start from the shifted previous solution only: on pepper/circle_fast the shifted active set
# as well costs 2.3x the DAQP iterations (1252 against 537 in 99 steps; none: 545), because the
# bounds active in one plan are not those of the next (`python benchmarks/bench_pepper.py`)
solver: {method: lexicographic, backend: daqp, hot_start: solution}
