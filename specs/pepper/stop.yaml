# Robot demo stop: 3 s at zero velocity.
kind: scenario
name: stop
controller: controller.yaml
motion:
  - {duration: 3.0}
