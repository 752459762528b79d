# Seven steps in place (the original's walk_parameters__walk_in_place_7_steps).
kind: scenario
name: walk_in_place
controller: controller.yaml
references:
  com_velocity: [0.0, 0.0]
