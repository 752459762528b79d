# The quadrotor from hover at 1 m through a waypoint sequence; the last waypoint is on the
# ground, below the geofence's floor (z >= 0.2 m): the quadrotor holds 0.2 m above it
# (level 2 before level 3).
kind: scenario
name: quadrotor_hover
controller: controller_quadrotor_hover.yaml
initial_state: {position: [0.0, 0.0, 1.0]}
references:
  waypoint:
    - {at: 0.0, value: [1.0, 1.0, 1.5]}
    - {at: 4.0, value: [-1.0, 1.0, 2.0]}
    - {at: 8.0, value: [1.0, -1.0, 1.0]}
    - {at: 12.0, value: [0.0, 0.0, 0.0]}
duration: 16.0
