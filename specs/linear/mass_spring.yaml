# The oscillator released 1 m from rest: the spring pulls with 4 N, the bounded force (1 N)
# takes the energy out in about one period (π s) and holds the mass at rest.
kind: scenario
name: mass_spring
controller: controller_mass_spring.yaml
initial_state: {position: 1.0}
duration: 12.0
