# The original's Hierarchy01 (position mode): the base follows the motion's position
# (a position segment's target, or the commanded path of a velocity segment) with gain
# 0.7071 (weight 0.5) instead of tracking the velocity.
kind: mpc
extends: controller.yaml
name: pepper_position
tasks:
  base_position: {expression: base_position, track: base_position_ref, gain: 0.707106781186548}
hierarchy:
  - [base_velocity_bounds, body_position_bounds, cop_bounds, base_acceleration_bounds]
  - [base_position, base_jerk, body_jerk, cop_centering]
