# Robot demos circle-slow, -medium, -fast in a row: 0.4 m/s at 0.2, 0.6, 1.0 rad/s, 10 s each, with 3 s standstill before and after.
kind: scenario
name: circles
controller: controller.yaml
motion:
  - {duration: 3.0}
  - {duration: 10.0, velocity: [0.4, 0.0], angular_velocity: 0.2}
  - {duration: 10.0, velocity: [0.4, 0.0], angular_velocity: 0.6}
  - {duration: 10.0, velocity: [0.4, 0.0], angular_velocity: 1.0}
  - {duration: 3.0}
