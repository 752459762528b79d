# The original's motion_parameters_circle.yaml (its regression test): 0.1 m/s forward while turning at 0.2 rad/s, 9.9 s.
kind: scenario
name: circle
controller: controller.yaml
motion:
  - {duration: 9.9, velocity: [0.1, 0.0], angular_velocity: 0.2}
