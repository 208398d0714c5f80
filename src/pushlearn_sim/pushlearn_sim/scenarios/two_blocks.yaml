# The two-object scenario of thesis §5.2.5: the world of thesis.yaml plus the red block
# (Table 5.1) centred at (-0.6, 0.35), so that its near edge is as far from the actuator's
# starting line as the blue block's.
name: two_blocks
description: Actuator, the blue block at (0, 0.25) and the red block at (-0.6, 0.35).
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
    start: {x: -0.6, y: 0.35, yaw: 0.0}
    color: [0.9, 0.15, 0.1, 1.0]
