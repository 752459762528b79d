# Standing in the initial double support for 30 s (the original's walk_parameters__stand_still):
# no steps; the run ends when the double support can no longer fill the horizon (t = 28.4 s).
kind: scenario
name: stand_still
controller: controller.yaml
overrides:
  gait.steps: 0
  gait.first_single_support: none
  gait.first_stance_duration: 30.0
references:
  com_velocity: [0.0, 0.0]
