# Three levels whose middle level conflicts with itself: x0 + x1 = 2 and x0 + x1 = 0
# cannot both hold, so level 2 settles for x0 + x1 = 1 (violations +1 and -1, objective 2);
# level 3 then picks, among those points, the one closest to x0 = 3: x = (3, -2)... but
# level 1 bounds x1 >= -1, so x = (2, -1) with level-3 violation -1.
kind: problem
name: three_levels_conflict
variables:
  x: 2
tasks:
  floor:
    bounds: {variable: x, indices: [1], lower: -1}
  sum_two:
    terms: {x: [[1, 1]]}
    equals: 2
  sum_zero:
    terms: {x: [[1, 1]]}
    equals: 0
  prefer_x0:
    terms: {x: [[1, 0]]}
    equals: 3
hierarchy:
  - [floor]
  - [sum_two, sum_zero]
  - [prefer_x0]
