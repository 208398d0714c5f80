# Load-test world: the actuator and 24 cubes of 0.1 m in a 6 x 4 grid (0.3 m apart),
# the first row 0.25 m ahead of the actuator. Same materials as thesis.yaml.
name: many_objects
description: Actuator and 24 cubes in a grid, for load and throughput tests.
gravity: -9.81
ground: {friction: 1.0}
objects:
  - {name: actuator, id: 0, shape: sphere, size: [0.025], mass: 10.0, friction: 0.01,
     start: {x: 0.0, y: 0.0}, color: [0.05, 0.05, 0.05, 1.0]}
  - {name: cube_01, id: 1, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.75, y: 0.25}}
  - {name: cube_02, id: 2, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.45, y: 0.25}}
  - {name: cube_03, id: 3, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.15, y: 0.25}}
  - {name: cube_04, id: 4, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.15, y: 0.25}}
  - {name: cube_05, id: 5, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.45, y: 0.25}}
  - {name: cube_06, id: 6, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.75, y: 0.25}}
  - {name: cube_07, id: 7, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.75, y: 0.55}}
  - {name: cube_08, id: 8, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.45, y: 0.55}}
  - {name: cube_09, id: 9, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.15, y: 0.55}}
  - {name: cube_10, id: 10, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.15, y: 0.55}}
  - {name: cube_11, id: 11, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.45, y: 0.55}}
  - {name: cube_12, id: 12, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.75, y: 0.55}}
  - {name: cube_13, id: 13, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.75, y: 0.85}}
  - {name: cube_14, id: 14, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.45, y: 0.85}}
  - {name: cube_15, id: 15, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.15, y: 0.85}}
  - {name: cube_16, id: 16, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.15, y: 0.85}}
  - {name: cube_17, id: 17, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.45, y: 0.85}}
  - {name: cube_18, id: 18, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.75, y: 0.85}}
  - {name: cube_19, id: 19, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.75, y: 1.15}}
  - {name: cube_20, id: 20, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.45, y: 1.15}}
  - {name: cube_21, id: 21, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: -0.15, y: 1.15}}
  - {name: cube_22, id: 22, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.15, y: 1.15}}
  - {name: cube_23, id: 23, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.45, y: 1.15}}
  - {name: cube_24, id: 24, shape: box, size: [0.1, 0.1, 0.1], mass: 1.0,
     friction: 0.9, spinning_friction: 0.045, start: {x: 0.75, y: 1.15}}
