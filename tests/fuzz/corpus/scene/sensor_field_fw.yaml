# sensor_field with a small fixed-wing UAV instead of the ground robot: five pairs of circular
# obstacles seen through a noisy range sensor (sensor family, static); it plans Dubins curves in
# the plane (RRTConnect) and flies them at top speed with L1 guidance.
name: sensor_field_fw
alpha: 0.9
world: {x: [-16, 16], y: [-10, 10]}   # m
ego:
  start: [-15, 0]         # m
  goal: [15, 0]           # m
  model: fixed_wing
  speed: 2                # m/s: top speed, flown throughout
  min_speed: 1.5          # m/s
  turn_radius: 1          # m: tightest turn at top speed (plans use 1.25 m)
  separation: 0.4         # m: required separation radius
  acceleration: 2         # m/s^2: the flight controller's limit
  goal_tolerance: 0.3     # m
time:
  horizon: 60             # s: the flights' time limit
  slice: 60               # s (static scene: one space per obstacle)
  control_step: 0.005     # s: the guidance looks 0.0625 s ahead (10% of the 1.25 m planned radius)
planner:
  name: RRTConnect        # RRT* needs a symmetric space; Dubins curves are not
  iterations: 100000    # iterations per run at most (RRTConnect stops at its first path)
  repetitions: 10
episodes: 100             # flights per solved plan
obstacles:
  - {family: sensor, instance: 1, position: [-8, 4.3], visible: 100}
  - {family: sensor, instance: 2, position: [-8, -4.3], visible: 100}
  - {family: sensor, instance: 3, position: [0, 0], visible: 100}
  - {family: sensor, instance: 4, position: [8, 4.5], visible: 100}
  - {family: sensor, instance: 5, position: [8, -4.1], visible: 100}
