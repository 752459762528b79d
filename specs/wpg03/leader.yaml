# The leader (3.6.1): tracks a straight path at 0.1 m/s, then from 4 s one veering left
# (0.1 m/s forward, 0.05 m/s left), while the partner at the other end of the object resists
# its velocity (damping 10 N·s/m, measured and predicted constant).
kind: scenario
name: leader
controller: controller_leader.yaml
references:
  com_velocity: [{at: 0.0, value: [0.1, 0.0]}, {at: 4.0, value: [0.1, 0.05]}]
  first_stance_com_velocity: [0.1, 0.0]
external_wrench:
  partner: {damping: 10.0}
duration: until_plan_ends
