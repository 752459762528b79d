# walk_forward with the controller of wpg04_smooth_com.yaml (run: hmt simulate examples/wpg04_smooth_walk.yaml).
kind: scenario
name: smooth_walk
controller: wpg04_smooth_com.yaml
references:
  com_velocity: [0.1, 0.0]
  first_stance_com_velocity: [0.1, 0.0]
