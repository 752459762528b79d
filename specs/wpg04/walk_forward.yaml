# The original's regression test: HRP-2, 7 steps at 0.1 m/s (also during the first stance), Hierarchy00.
kind: scenario
name: walk_forward
controller: controller.yaml
references:
  com_velocity: [0.1, 0.0]               # m/s, in the frame of each stance
  first_stance_com_velocity: [0.1, 0.0]
  last_stance_com_velocity: [0.0, 0.0]
duration: until_plan_ends
