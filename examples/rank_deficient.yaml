# A rank-deficient level (two proportional rows, and a third that repeats the first) above
# a regularisation: level 1 fixes only x0 + 2 x1 = 1 (the rows agree: 2 x0 + 4 x1 = 2);
# level 2 then gives the minimum-norm point of that line, x = (0.2, 0.4).
kind: problem
name: rank_deficient
variables:
  x: 2
tasks:
  line:
    terms: {x: [[1, 2], [2, 4], [1, 2]]}
    equals: [1, 2, 1]
  small:
    terms: {x: [[1, 0], [0, 1]]}
    equals: 0
hierarchy:
  - [line]
  - [small]
