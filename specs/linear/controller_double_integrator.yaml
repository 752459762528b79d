# A planar point robot as a double integrator: position p = [x, y] (m), velocity v (m/s),
# acceleration a (m/s², the controls).  Exactly discretised at T = 0.1 s (a held over each
# interval): p⁺ = p + T v + T²/2 a, v⁺ = v + T a, i.e. A = [[I, T I], [0, I]],
# B = [[T²/2 I], [T I]] with T²/2 = 0.005.  Discrete dynamics run the closed loop at T.
kind: mpc
name: double_integrator
horizon: {N: 20, T: 0.1}
model:
  type: linear
  states: {position: [x, y], velocity: [vx, vy]}
  controls: {acceleration: [ax, ay]}
  A:
    - [1, 0, 0.1, 0]
    - [0, 1, 0, 0.1]
    - [0, 0, 1, 0]
    - [0, 0, 0, 1]
  B:
    - [0.005, 0]
    - [0, 0.005]
    - [0.1, 0]
    - [0, 0.1]
expressions:
  # signed distance across the corridor's centre line y = x / 2 (scaled by 1/cos: m across ≈ 0.894 this)
  across: position.y - 0.5 * position.x
tasks:
  velocity_limits: {expression: velocity, lower: -1.0, upper: 1.0}
  acceleration_limits: {expression: acceleration, lower: [-2.0, -2.0], upper: [2.0, 2.0]}
  corridor: {expression: across, lower: -0.5, upper: 0.5}
  waypoint: {expression: position, track: waypoint}
  effort: {expression: acceleration, track: 0.0, gain: 0.1}
hierarchy:
  - [velocity_limits, acceleration_limits]   # the robot's limits
  - [corridor]                               # stay in the corridor
  - [waypoint, effort]                       # go to the waypoint, gently
solver: {method: lexicographic, backend: daqp}
