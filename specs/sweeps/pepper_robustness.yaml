# Pepper's circle_fast (0.5 m/s at 0.2 rad/s, the velocity bounds saturated) under noise on the
# measured base velocity and a body heavier or lighter than the controller's model: Monte
# Carlo, 8 samples per noise level, each with its own noise seed and simulated body mass
# (the model's 12.34 kg, standard deviation 1.5 kg).  The success rate over the noise level:
# `hmt sweep sweeps/pepper_robustness` then `hmt plot pepper_robustness.parquet -o fig.png`.
kind: sweep
name: pepper_robustness
scenario: pepper/circle_fast
set:
  disturbances: [{noise: {std: {base_position: 0.002, base_velocity: 0.0}, seed: 0}}]
parameters:
  disturbances.0.noise.std.base_velocity: [0.0, 0.025, 0.05, 0.075, 0.1]   # m/s
samples:
  count: 8
  seed: 1
  seed_key: disturbances.0.noise.seed
  distributions:
    plant.robot.body.mass: {normal: {mean: 12.3389, std: 1.5}}   # kg
output: pepper_robustness.parquet
