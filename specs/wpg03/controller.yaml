# WPG v.03 (manual Part II ch.3): the CoM controlled by its jerk, an external wrench at the
# CoM in the CoP (3.8), CoP in the support frames and variable footsteps as in v.04, the
# original's hierarchy and gains (wpg03 config).  A task's rows are scaled by its gain, so its
# squared norm is weighted by gain²: CoM jerk 5e-7 (gain 7.07e-4), CoP centring 25 (gain 5),
# CoM velocity 0.5 (gain 0.7071).
kind: mpc
name: wpg03
robot: ../robots/hrp2.yaml                 # its mass enters the CoP (m g - f^z)
horizon: {N: 16, T: 0.1}
model: {type: point_mass, control: com_jerk, wrench: predicted, prediction: constant}
gait:
  single_support: 0.7
  transitional_double_support: 0.1
  first_stance: ds
  first_stance_duration: 0.3
  first_single_support: rss
  steps: 7
  last_stance: ds
  last_stance_duration: 2.9
tasks:
  footstep_bounds: {expression: footsteps_local, within: footstep_region}
  cop_bounds: {expression: cop_local, within: cop_support}
  com_jerk: {expression: com_jerk, track: 0.0, gain: 7.07106781186548e-04}
  cop_position: {expression: cop_local, track: 0.0, gain: 5.0}
  com_velocity: {expression: com_velocity, track: walk_velocity, gain: 0.707106781186548}
hierarchy:
  - [footstep_bounds, cop_bounds]
  - [com_jerk, cop_position, com_velocity]
solver: {method: lexicographic, backend: daqp}
