# walk_forward pushed sideways in the third single support (right foot on the ground, the
# left foot swinging, t in [2.0, 2.7) s): the CoM velocity jumps by 0.1 m/s to the left at
# t = 2.2 s.  The variable-footstep controller recovers by placing the left foot farther out
# (it recovers up to 0.136 m/s pushed at 2.2 s, 0.12 at 2.1 s, 0.24 at 2.5 s); with
# `--set controller=controller_fixed_footsteps.yaml` it falls (from 0.081 m/s at any instant).
kind: scenario
name: push_recovery
controller: controller.yaml
references:
  com_velocity: [0.1, 0.0]               # m/s, in the frame of each stance
  first_stance_com_velocity: [0.1, 0.0]
  last_stance_com_velocity: [0.0, 0.0]
disturbances:
  - push: {at: 2.2, velocity: [0.0, 0.1]}   # m/s, world: to the left
duration: until_plan_ends
