# Object-object interactions with two equal blocks: the world of thesis.yaml plus a second
# blue block (Table 5.1's blue block, its own id 3) behind the first along the push
# direction (+y), its near edge 0.1 m beyond the first block's far edge and shifted 0.2 m
# sideways, so a push of the first block turns it as well as moving it.
name: object_object_blue
description: Actuator, the blue block at (0, 0.25) and a second blue block at (0.2, 0.45).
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
  - name: blue_2
    id: 3
    shape: box
    size: [0.5, 0.1, 0.1]
    mass: 1.0
    friction: 0.9
    spinning_friction: 0.045
    start: {x: 0.2, y: 0.45, yaw: 0.0}
    color: [0.1, 0.3, 0.9, 1.0]
