# Robot demo "8": 0.4 m/s, a full circle left then right at 0.4 rad/s (15.708 s = 2π/0.4 each), with 3 s standstill before and after.
kind: scenario
name: figure_eight
controller: controller.yaml
motion:
  - {duration: 3.0}
  - {duration: 15.708, velocity: [0.4, 0.0], angular_velocity: 0.4}
  - {duration: 15.708, velocity: [0.4, 0.0], angular_velocity: -0.4}
  - {duration: 3.0}
