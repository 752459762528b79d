# How large a sideways push walk_forward recovers from, with footsteps the MPC places
# (wpg04/controller) and with footsteps fixed in advance (wpg04/controller_fixed_footsteps):
# the lateral CoM velocity change of wpg04/push_recovery from 0 to 0.4 m/s, at four instants
# of its third single support (right foot on the ground, t in [2.0, 2.7) s).
# `hmt sweep sweeps/push_recovery` then `hmt plot push_recovery.parquet -o push_recovery.png`.
kind: sweep
name: push_recovery
scenario: wpg04/push_recovery
parameters:
  disturbances.0.push.velocity.1: {linspace: [0.0, 0.4, 17]}   # m/s, to the left: steps of 0.025
  disturbances.0.push.at: [2.0, 2.2, 2.4, 2.6]                  # s
  controller: [wpg04/controller, wpg04/controller_fixed_footsteps]
output: push_recovery.parquet
