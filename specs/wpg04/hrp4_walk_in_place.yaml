# HRP-4 (its feet and initial state) walking in place for 7 steps.
kind: scenario
name: hrp4_walk_in_place
controller: controller.yaml
robot: ../robots/hrp4.yaml
references:
  com_velocity: [0.0, 0.0]
