# A mass on a spring with a damper: m ẍ = -k x - c ẋ + F, with m = 1 kg, k = 4 N/m
# (ω = 2 rad/s, a period of π s), c = 0.1 N·s/m; the force F (N) is the control, |F| <= 1 N.
# Outputs: the spring's force -k x and the net force on the mass -k x - c ẋ + F (= m ẍ,
# with D = [1]: the control acts on it directly).  Discretised by a zero-order hold at
# T = 0.2 s (the horizon: 30 intervals, 6 s) and at T_s = 0.1 s (the closed loop).
kind: mpc
name: mass_spring
horizon: {N: 30, T: 0.2, T_s: 0.1}
model:
  type: linear
  states: {position: 1, velocity: 1}
  controls: {force: 1}
  outputs: {spring_force: 1, net_force: 1}
  A_c:
    - [0, 1]
    - [-4, -0.1]
  B_c:
    - [0]
    - [1]
  C:
    - [-4, 0]
    - [-4, -0.1]
  D:
    - [0]
    - [1]
tasks:
  force_limits: {expression: force, lower: -1.0, upper: 1.0}
  rest_position: {expression: position, track: 0.0}
  rest_velocity: {expression: velocity, track: 0.0, gain: 0.5}
  effort: {expression: force, track: 0.0, gain: 0.1}
hierarchy:
  - [force_limits]
  - [rest_position, rest_velocity, effort]
