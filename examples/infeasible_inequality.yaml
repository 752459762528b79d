# The manual's infeasible inequality 1 <= sum(x) <= -1 (humoto's TaskInfeasibleInequality)
# on a soft level.  A single row with lower > upper is not a well-defined task (manual 2.1)
# and hmt rejects it, so it is written as the two rows sum(x) >= 1 and sum(x) <= -1.
# The least-squares compromise is sum(x) = 0 with violations -1 and +1 (objective 2);
# level 3 then makes x as small as possible: x = 0.  With method qp (level 1 hard) the same
# rows on level 1 give status "infeasible".
kind: problem
name: infeasible_inequality
variables:
  x: 3
tasks:
  bounds:
    bounds: {variable: x, lower: -10, upper: 10}
  infeasible:
    terms: {x: [[1, 1, 1], [1, 1, 1]]}
    lower: [1, -.inf]
    upper: [.inf, -1]
  small:
    terms: {x: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
    equals: 0
hierarchy:
  - [bounds]
  - [infeasible]
  - [small]
