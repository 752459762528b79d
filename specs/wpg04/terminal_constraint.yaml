# walk_forward with the original's Hierarchy02: terminal constraint in the first level.
kind: scenario
name: terminal_constraint
controller: controller_terminal.yaml
references:
  com_velocity: [0.1, 0.0]
  first_stance_com_velocity: [0.1, 0.0]
