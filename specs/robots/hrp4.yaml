# HRP-4 (the original's robot_hrp4.yaml and initial_state_hrp4.yaml).
kind: robot
name: HRP-4
feet:
  max_step_length: 0.2
  min_feet_distance: 0.1569
  max_feet_distance: 0.25
  default_feet_distance: 0.1569
  foot_length: 0.144
  foot_width: 0.04
initial_state:
  stance: ds
  com: {position: [0.0, 0.0, 0.75]}
  feet:
    left: {position: [0.0, 0.07845, 0.0], yaw: 0.0}
    right: {position: [0.0, -0.07845, 0.0], yaw: 0.0}
