# The original's Hierarchy03: the terminal constraint on a level of its own (three levels;
# the original needed the non-public LexLS for it).
kind: mpc
extends: controller.yaml
name: wpg04_terminal_3_levels
tasks:
  terminal: {expression: capture_point_velocity_end, equals: 0.0}
hierarchy:
  - [footstep_bounds, cop_bounds]
  - [terminal]
  - [com_velocity, cop_position, cop_velocity]
