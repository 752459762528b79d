# A walk that turns 90° to the left: 11 steps, each stepping foot turned by pi/20 relative to
# the other; the 10 increments after the first step add up to pi/2.
kind: scenario
name: turn
controller: controller.yaml
overrides:
  gait.steps: 11
  gait.yaw_increment: 0.15707963267948966
references:
  com_velocity: [0.1, 0.0]
  first_stance_com_velocity: [0.1, 0.0]
