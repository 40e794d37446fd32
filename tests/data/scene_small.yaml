# A small static scene for the tests: two sensor obstacles, short runs.
name: test_small
alpha: 0.9
world: {x: [-10, 10], y: [-6, 6]}
ego: {start: [-9, 0], goal: [9, 0], speed: 2, separation: 0.4, acceleration: 2, goal_tolerance: 0.3}
time: {horizon: 40, slice: 40}
planner: {name: RRTConnect, iterations: 20000, repetitions: 2}
episodes: 4
obstacles:
  - {family: sensor, instance: 3, position: [-3, 0.5], visible: 60}
  - {family: sensor, instance: 4, position: [3, -0.5], visible: 60}
