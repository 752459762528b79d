# Solo carrying (3.5): a 5 kg object held 0.3 m in front of the CoM (its offset held constant,
# 3.46; controller.model.object_offset=predicted_com makes it follow the predicted CoM,
# 3.47-3.49).  7 steps at 0.1 m/s, then standing: the CoM settles 0.3·5/(38.05+5) = 0.0348 m
# behind the CoP, so that robot and object balance over the support.
kind: scenario
name: carry_object
controller: controller.yaml
references:
  com_velocity: [0.1, 0.0]
  first_stance_com_velocity: [0.0, 0.0]
external_wrench:
  object: {mass: 5.0, offset: [0.3, 0.0, 0.0]}
duration: until_plan_ends
