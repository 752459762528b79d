# WPG v.04 (manual Part II ch.2): the point mass controlled by the CoP position, automatic
# footstep placement, the original's Hierarchy00 with its default gains.
# A task's rows are scaled by its gain, so its squared norm is weighted by gain²:
#   com_velocity 0.5 (gain 0.7071), cop_velocity 0.05 (gain 0.2236), cop_position 150 (gain 12.247),
# i.e. the manual's alpha = 1, beta = 0.1, gamma = 300 in (alpha/2)||.||² (2.39).
kind: mpc
name: wpg04
robot: ../robots/hrp2.yaml
horizon: {N: 16, T: 0.1}                 # T_s (control period) and T_tds default to T
model: {type: point_mass, control: cop_position}
gait:
  single_support: 0.7
  transitional_double_support: 0.1
  first_stance: ds
  first_stance_duration: 0.3
  first_single_support: rss              # right foot supports first: the left foot steps first
  steps: 7
  last_stance: ds
  last_stance_duration: 2.9
  yaw_increment: 0.0
  step_height: 0.07
variables: {cop: support_frames, footsteps: previous_footstep_frames}
tasks:
  footstep_bounds: {expression: footsteps_local, within: footstep_region}
  cop_bounds: {expression: cop_local, within: cop_support}
  com_velocity: {expression: com_velocity, track: walk_velocity, gain: 0.707106781186548}
  cop_position: {expression: cop_local, track: 0.0, gain: 12.2474487139159}
  cop_velocity: {expression: cop_velocity, track: 0.0, gain: 0.223606797749979}
hierarchy:
  - [footstep_bounds, cop_bounds]
  - [com_velocity, cop_position, cop_velocity]
solver: {method: lexicographic, backend: daqp}
