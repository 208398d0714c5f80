# Object-object interactions (the open problem of thesis §3.3.3, §6.1.4): the world of
# thesis.yaml plus the red block of Table 5.1 behind the blue block along the push
# direction (+y). Here its near edge is 0.1 m beyond the blue block's far edge, centred on
# it, so a central push of 150 frames drives the blue block into the red one. The
# object_object experiment (pushlearn_models evaluation.protocol) moves the red block to
# other gaps and lateral offsets run by run with set_pose.
name: object_object
description: Actuator, the blue block at (0, 0.25) and the red block behind it at (0, 0.55).
gravity: -9.81
ground: {friction: 1.0}
objects:
  - name: actuator
    id: 0
    shape: sphere
    size: [0.025]
    mass: 10.0
    friction: 0.01
    start: {x: 0.0, y: 0.0}
    color: [0.05, 0.05, 0.05, 1.0]
  - name: blue
    id: 1
    shape: box
    size: [0.5, 0.1, 0.1]
    mass: 1.0
    friction: 0.9
    spinning_friction: 0.045
    start: {x: 0.0, y: 0.25, yaw: 0.0}
    color: [0.1, 0.3, 0.9, 1.0]
  - name: red
    id: 2
    shape: box
    size: [0.3, 0.3, 0.1]
    mass: 1.0
    friction: 0.9
    spinning_friction: 0.045
    start: {x: 0.0, y: 0.55, yaw: 0.0}
    color: [0.9, 0.15, 0.1, 1.0]
