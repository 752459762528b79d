# Pepper (SoftBank/Aldebaran) as the two point masses of the manual, Part III ch.1, with the
# original's parameters (modules/pepper_mpc: robot_parameters.yaml, initial_state_pepper.yaml)
# and wheel geometry (modules/pepper_ik: model_description.h).  SI units, base frame x forward.
kind: robot
name: pepper
gravity: 9.8                             # m/s², the original's constant
base:
  mass: 16.34234                         # kg, the URDF's Tibia
  com_height: 0.125564931735602          # m
  # The manual derives r = 88.05 mm from the wheel triangle and assumes 70 mm (1.1); the
  # original's robot_parameters.yaml says 0.7, a slip by a factor 10.  The CoP stays in the
  # square inscribed in this circle: half-side r/√2 = 0.0495 m (the manual's (1.12) prints √2·r).
  support_radius: 0.07                   # m
  max_velocity: 0.5                      # m/s, nominal: the square ±0.3536 m/s per axis
  max_acceleration: 1.0                  # m/s², nominal: ±0.7071 m/s² per axis
body:
  mass: 12.3389                          # kg: head, hip, arms, neck, pelvis, torso
  com_height: 0.75                       # m, lowered from 0.7631 for a larger feasible area
  offset_bounds: {lower: [-0.06, -0.03], upper: [0.06, 0.03]}   # body CoM - base CoM, base frame (m)
wheels:                                  # contact point (base frame), yaw of the wheel frame, radius
  - {position: [0.09, 0.155], yaw: 1.07519348146676, radius: 0.07}     # front left
  - {position: [0.09, -0.155], yaw: -1.07519348146676, radius: 0.07}   # front right
  - {position: [-0.17, 0.0], yaw: -3.14159265358979, radius: 0.07}     # back
max_wheel_velocity: 6.28319              # rad/s, each wheel
initial_state:
  base: {position: [0.0, 0.0]}
  body: {position: [-0.00656061094036387, 0.0]}   # the default pose's body CoM
  yaw: 0.0
