# The original's motion_parameters_line.yaml: 0.1 m/s forward (robot frame) for 9.9 s.
kind: scenario
name: line
controller: controller.yaml
motion:
  - {duration: 9.9, velocity: [0.1, 0.0]}
