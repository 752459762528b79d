# The follower (3.6.2): a partner pulls the hands forward, measured by a wrist sensor 0.3 m in
# front of the CoM (moved to the CoM by (3.42)-(3.43)): nothing for 1 s, a pull rising to
# 10 N in 1 s, a constant 10 N (the impedance predicts 10 / 100 = 0.1 m/s), from 6 s a ramp
# of +2 N/s up to 8 s (14 N), then 14 N held.
kind: scenario
name: follower
controller: controller_follower.yaml
references:
  com_velocity: [0.0, 0.0]
external_wrench:
  partner:
    frame: {position: [0.3, 0.0, 0.0], yaw: 0.0}
    profile:
      - {at: 0.0}
      - {at: 1.0, force_rate: [10.0, 0.0, 0.0]}
      - {at: 2.0, force: [10.0, 0.0, 0.0]}
      - {at: 6.0, force: [10.0, 0.0, 0.0], force_rate: [2.0, 0.0, 0.0]}
      - {at: 8.0, force: [14.0, 0.0, 0.0]}
duration: until_plan_ends
