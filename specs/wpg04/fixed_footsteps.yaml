# walk_forward with the original's Hierarchy01: footsteps fixed at the longest step.
kind: scenario
name: fixed_footsteps
controller: controller_fixed_footsteps.yaml
references:
  com_velocity: [0.1, 0.0]
  first_stance_com_velocity: [0.1, 0.0]
