# A quadrotor linearised at hover (small angles, yaw ≈ 0; world x forward, y left, z up).
# Physics: mass m = 0.5 kg, inertia diag(I_xx, I_yy, I_zz) = (4.9e-3, 4.9e-3, 8.8e-3) kg·m²,
# g = 9.81 m/s².  States: position [x, y, z] (m), attitude [roll φ, pitch θ, yaw ψ] (rad),
# their rates.  Controls: thrust δF = F - m g (N, the deviation from the hover thrust
# m g = 4.905 N) and the body torques [τx, τy, τz] (N·m).  About hover:
#   ẍ = g θ,  ÿ = -g φ,  z̈ = δF / m,  φ̈ = τx / I_xx,  θ̈ = τy / I_yy,  ψ̈ = τz / I_zz
# so A_c has g = 9.81 and -9.81 at (vx, pitch) and (vy, roll); B_c has 1/m = 2,
# 1/I_xx = 1/I_yy = 204.0816 and 1/I_zz = 113.6364.  Discretised by a zero-order hold at
# T = 0.1 s (the horizon and the closed loop).
kind: mpc
name: quadrotor_hover
horizon: {N: 20, T: 0.1}
model:
  type: linear
  states:
    position: [x, y, z]
    attitude: [roll, pitch, yaw]
    velocity: [vx, vy, vz]
    angular_velocity: [p, q, r]
  controls:
    thrust: [dF]
    torque: [tx, ty, tz]
  A_c:
    #  x  y  z  φ      θ     ψ  vx vy vz p  q  r
    - [0, 0, 0, 0,     0,    0, 1, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0,     0,    0, 0, 1, 0, 0, 0, 0]
    - [0, 0, 0, 0,     0,    0, 0, 0, 1, 0, 0, 0]
    - [0, 0, 0, 0,     0,    0, 0, 0, 0, 1, 0, 0]
    - [0, 0, 0, 0,     0,    0, 0, 0, 0, 0, 1, 0]
    - [0, 0, 0, 0,     0,    0, 0, 0, 0, 0, 0, 1]
    - [0, 0, 0, 0,     9.81, 0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0, -9.81, 0,    0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0,     0,    0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0,     0,    0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0,     0,    0, 0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0,     0,    0, 0, 0, 0, 0, 0, 0]
  B_c:
    #  δF τx        τy        τz
    - [0, 0,        0,        0]
    - [0, 0,        0,        0]
    - [0, 0,        0,        0]
    - [0, 0,        0,        0]
    - [0, 0,        0,        0]
    - [0, 0,        0,        0]
    - [0, 0,        0,        0]
    - [0, 0,        0,        0]
    - [2, 0,        0,        0]
    - [0, 204.0816, 0,        0]
    - [0, 0,        204.0816, 0]
    - [0, 0,        0,        113.6364]
regions:
  # the geofence: x, y within ±2 m, z from 0.2 m to 2.5 m
  geofence: {lower: [-2.0, -2.0, 0.2], upper: [2.0, 2.0, 2.5]}
tasks:
  # total thrust between 0 and 2 m g: δF within ±m g
  thrust_limits: {expression: thrust, lower: -4.905, upper: 4.905}
  # roll and pitch within ±0.35 rad (20°) at every interval
  roll_limits: {expression: attitude.roll, lower: -0.35, upper: 0.35}
  pitch_limits: {expression: attitude.pitch, lower: -0.35, upper: 0.35}
  # a speed limit keeps the stopping distance short (v² / (2 g tan 0.35) = 0.33 m at 1.5 m/s):
  # the geofence is bounded at the horizon's samples, and the plan must be able to stop in it
  speed_limits: {expression: velocity, lower: -1.5, upper: 1.5}
  geofence: {expression: position, within: geofence}
  waypoint: {expression: position, track: waypoint}
  heading: {expression: attitude.yaw, track: 0.0}
  thrust_effort: {expression: thrust, track: 0.0, gain: 0.05}
  torque_effort: {expression: torque, track: 0.0, gain: 1.0}
hierarchy:
  - [thrust_limits, roll_limits, pitch_limits, speed_limits]
  - [geofence]
  - [waypoint, heading, thrust_effort, torque_effort]
