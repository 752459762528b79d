# The original's motion_parameters_stand.yaml: stand still for 9.9 s.
kind: scenario
name: stand
controller: controller.yaml
motion:
  - {duration: 9.9, velocity: [0.0, 0.0]}
