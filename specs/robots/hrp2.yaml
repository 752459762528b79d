# HRP-2 (the original's RobotFootParameters defaults and initial_state_hrp2.yaml).
kind: robot
name: HRP-2
mass: 38.05487                       # kg, the original wpg03 RobotParameters (used by com_jerk controllers)
feet:                                # metres; footsteps relative to the preceding support foot
  max_step_length: 0.2
  min_feet_distance: 0.19
  max_feet_distance: 0.3
  default_feet_distance: 0.19        # feet centres in an aligned double support
  foot_length: 0.1372
  foot_width: 0.058
initial_state:
  stance: ds
  com: {position: [0.0, 0.0, 0.814]}     # z: constant CoM height (omega = sqrt(9.8 / 0.814))
  feet:
    left: {position: [0.0, 0.095, 0.0], yaw: 0.0}
    right: {position: [0.0, -0.095, 0.0], yaw: 0.0}
