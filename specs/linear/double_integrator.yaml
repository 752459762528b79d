# The double integrator through four waypoints: the second one, (2, 2), lies outside the
# corridor |y - x/2| <= 0.5, so the robot stops at its edge (level 2 before level 3).
kind: scenario
name: double_integrator
controller: controller_double_integrator.yaml
initial_state: {position: [0.0, 0.0], velocity: [0.0, 0.0]}
references:
  waypoint:
    - {at: 0.0, value: [2.0, 1.0]}
    - {at: 4.0, value: [2.0, 2.0]}
    - {at: 8.0, value: [4.0, 2.0]}
    - {at: 12.0, value: [0.0, 0.0]}
duration: 18.0
