# walk_forward with the original's Hierarchy03: the terminal constraint on its own level.
kind: scenario
name: terminal_constraint_3_levels
controller: controller_terminal_3_levels.yaml
references:
  com_velocity: [0.1, 0.0]
  first_stance_com_velocity: [0.1, 0.0]
