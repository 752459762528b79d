# walk_forward turning each stepping foot by +0.1 rad relative to the other (theta_increment 0.1).
kind: scenario
name: rotating_feet
controller: controller.yaml
overrides:
  gait.yaw_increment: 0.1
references:
  com_velocity: [0.1, 0.0]
  first_stance_com_velocity: [0.1, 0.0]
