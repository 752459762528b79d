# The original's Hierarchy01: Hierarchy00 with the footsteps fixed (x at the longest step,
# y at the inner bound), i.e. lower = upper in the footstep bounds.
kind: mpc
extends: controller.yaml
name: wpg04_fixed_footsteps
tasks:
  footstep_bounds: {expression: footsteps_local, within: footstep_fixed}
