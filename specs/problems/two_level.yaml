# yaml-language-server: $schema=../../schemas/problem.schema.json
# The design.md example as a two-level QP: hard constraints, then a weighted objective.
# Solve it both ways:  hmt solve examples/two_level_qp.yaml [--method qp]
kind: problem
name: two_level
variables:
  x: 3
  y: 2
tasks:
  box:
    bounds:
      variable: x
      indices: [0, 2]
      lower: [-1, -1]
      upper: 1.0
  limit:                       # x0 + x1 + x2 + y0 <= 1
    terms: {x: [[1, 1, 1]], y: [[1, 0]]}
    upper: [1.0]
  track:                       # x0 = 0.5, x1 = 2 (conflicts with limit)
    terms: {x: [[1, 0, 0], [0, 1, 0]]}
    equals: [0.5, 2.0]
  regularise:                  # y = 0, x2 = 0: makes the solution unique
    terms: {x: [[0, 0, 1], [0, 0, 0], [0, 0, 0]], y: [[0, 0], [1, 0], [0, 1]]}
    equals: 0
hierarchy:
  - [box, limit]
  - [{task: track, weight: 10.0}, {task: regularise, weight: 1.0e-3}]
solver:
  method: qp
