# The original's Hierarchy02: Hierarchy00 plus the terminal constraint (capture-point
# velocity at the end of the horizon = 0) among the hard constraints of the first level.
kind: mpc
extends: controller.yaml
name: wpg04_terminal
tasks:
  terminal: {expression: capture_point_velocity_end, equals: 0.0}
hierarchy:
  - [footstep_bounds, cop_bounds, terminal]
  - [com_velocity, cop_position, cop_velocity]
