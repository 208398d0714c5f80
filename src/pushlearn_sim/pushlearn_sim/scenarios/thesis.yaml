# The world of the Push Task Simulation (thesis §5.1, Table 5.1; §5.2.1).
# Bullet multiplies the friction coefficients of two touching bodies: with the ground at 1.0
# the block-ground coefficient is the block's 0.9 and actuator-block is 0.01 x 0.9.
# The block's spinning friction stands in for ODE's per-axis friction pyramid on the long
# face, so that off-centre pushes rotate the block as in the thesis (§5.2.1).
name: thesis
description: Spherical actuator at the origin and the blue block 0.25 m ahead of it.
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
