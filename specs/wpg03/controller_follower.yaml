# The follower (3.6.2): the impedance objective (3.57) ||G_mbk C - S_xy F|| replaces the
# velocity reference: per axis m c̈ + b ċ - f = 0 with m = 1 kg, b = 100 N·s/m, written
# divided by b (the original normalises by the damping): under a constant pull f the CoM
# settles at the velocity f / b.  The measured force is predicted constant over the horizon
# (3.40, the constant-acceleration model); controller.model.prediction=linear extrapolates it
# at its measured rate (3.41, the constant-jerk model).
kind: mpc
extends: controller.yaml
name: wpg03_follower
gait: {steps: 14}                          # walking through the 14 N part of the follower scenario
tasks:
  impedance: {expression: "0.01 * com_acceleration + com_velocity - 0.01 * wrench_force", track: 0.0, gain: 0.707106781186548}
hierarchy:
  - [footstep_bounds, cop_bounds]
  - [com_jerk, cop_position, impedance]
