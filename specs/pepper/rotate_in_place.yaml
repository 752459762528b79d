# Robot demo rotate-in-place-medium: turn at +0.3 then -0.3 rad/s, 26.18 s each (1.25 turns), with 3 s standstill before and after.
kind: scenario
name: rotate_in_place
controller: controller.yaml
motion:
  - {duration: 3.0}
  - {duration: 26.18, velocity: [0.0, 0.0], angular_velocity: 0.3}
  - {duration: 26.18, velocity: [0.0, 0.0], angular_velocity: -0.3}
  - {duration: 3.0}
