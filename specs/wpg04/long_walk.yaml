# A long walk: 24 steps at 0.2 m/s (the original's default walking speed).
kind: scenario
name: long_walk
controller: controller.yaml
overrides:
  gait.steps: 24
references:
  com_velocity: [0.2, 0.0]
  first_stance_com_velocity: [0.2, 0.0]
