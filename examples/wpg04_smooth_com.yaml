# A variant of the shipped WPG v.04 controller, written only in YAML: the original's later
# TaskCoMAcceleration (asherikov/humoto) as one more objective, and a bound on the lateral CoM
# velocity on a level of its own between the hard bounds and the objectives.
kind: mpc
extends: ../specs/wpg04/controller.yaml
name: wpg04_smooth_com
expressions:
  lateral_velocity: com_velocity.y
tasks:
  com_acceleration: {expression: com_acceleration, track: 0.0, gain: 1.0}
  lateral_limit: {expression: lateral_velocity, lower: -0.05, upper: 0.05}
hierarchy:
  - [footstep_bounds, cop_bounds]
  - [lateral_limit]
  - [com_velocity, cop_position, cop_velocity, com_acceleration]
