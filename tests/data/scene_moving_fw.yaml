# A small moving scene with a fixed-wing ego: one motion obstacle crossing, Dubins curves in
# (x, y, heading, t) planned by STRRTstar.
name: test_moving_fw
alpha: 0.9
world: {x: [-1000, 1000], y: [-1000, 1000]}
ego: {start: [-900, 0], goal: [900, 0], model: fixed_wing, speed: 40, min_speed: 25,
      turn_radius: 150, separation: 40, acceleration: 10, goal_tolerance: 25}
time: {horizon: 70, slice: 5}
planner: {name: STRRTstar, iterations: 20000, repetitions: 2}
episodes: 3
obstacles:
  - {family: motion, instance: 6, position: [-250, -1300], rotation: 90, time_offset: 3, visible: 50}
