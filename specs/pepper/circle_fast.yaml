# The original's motion_parameters_circle_fast.yaml: 0.5 m/s forward at 0.2 rad/s, 9.9 s (beyond the nominal 0.354 m/s per axis: the velocity bounds saturate).
kind: scenario
name: circle_fast
controller: controller.yaml
motion:
  - {duration: 9.9, velocity: [0.5, 0.0], angular_velocity: 0.2}
