# Position mode (the original's Hierarchy01): go to [1.0, 0.5] and hold it, turning to 0.5 rad on the way.
kind: scenario
name: go_to
controller: controller_position.yaml
motion:
  - {duration: 8.0, position: [1.0, 0.5], angular_velocity: 0.0625}
