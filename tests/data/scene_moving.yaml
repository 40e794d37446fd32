# A small moving scene for the tests: one motion obstacle crossing, planned in (x, y, t).
name: test_moving
alpha: 0.9
world: {x: [-1000, 1000], y: [-1000, 1000]}
ego: {start: [-900, 0], goal: [900, 0], speed: 40, separation: 40, acceleration: 10, goal_tolerance: 25}
time: {horizon: 70, slice: 5}
planner: {name: RRT, iterations: 200000, repetitions: 2}
episodes: 3
obstacles:
  - {family: motion, instance: 6, position: [-250, -1300], rotation: 90, time_offset: 3, visible: 50}
