# Robot demo circular-forward-medium: 0.2 m/s turning left then right at 0.3 rad/s, 10.472 s each (half turns), with 3 s standstill before and after.
kind: scenario
name: s_curve
controller: controller.yaml
motion:
  - {duration: 3.0}
  - {duration: 10.472, velocity: [0.2, 0.0], angular_velocity: 0.3}
  - {duration: 10.472, velocity: [0.2, 0.0], angular_velocity: -0.3}
  - {duration: 3.0}
