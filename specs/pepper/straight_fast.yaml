# Robot demo move-straight-fast: 3 s standstill, 0.5 m/s forward for 7 s, 3 s standstill.
kind: scenario
name: straight_fast
controller: controller.yaml
motion:
  - {duration: 3.0}
  - {duration: 7.0, velocity: [0.5, 0.0]}
  - {duration: 3.0}
