# WPG v.03 without an external force: HRP-2, 7 steps at 0.1 m/s (the motion of an ordinary
# jerk-controlled walking MPC).
kind: scenario
name: walk
controller: controller.yaml
references:
  com_velocity: [0.1, 0.0]
  first_stance_com_velocity: [0.1, 0.0]
duration: until_plan_ends
