# Standing still but asked for 0.2 m/s forward in the double support (the original's
# walk_parameters__stand_lean_forward): the CoM leans forward as far as the CoP bounds allow.
kind: scenario
name: stand_lean_forward
controller: controller.yaml
overrides:
  gait.steps: 0
  gait.first_single_support: none
  gait.first_stance_duration: 30.0
references:
  com_velocity: [0.0, 0.0]
  first_stance_com_velocity: [0.2, 0.0]
