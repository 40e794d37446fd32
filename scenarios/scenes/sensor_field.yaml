# Five pairs of circular obstacles seen through a noisy range sensor (sensor family, static): a
# small ground robot crosses the field. Planned in the plane.
name: sensor_field
alpha: 0.9
world: {x: [-16, 16], y: [-10, 10]}   # m
ego:
  start: [-15, 0]         # m
  goal: [15, 0]           # m
  speed: 2                # m/s: cruise speed flown
  separation: 0.4         # m: required separation radius
  acceleration: 2         # m/s^2: the flight controller's limit
  goal_tolerance: 0.3     # m
time:
  horizon: 60             # s: the flights' time limit
  slice: 60               # s (static scene: one space per obstacle)
planner:
  name: RRTstar
  iterations: 10000     # iterations per run (RRT* refines its path until then)
  repetitions: 10
episodes: 100             # flights per solved plan
obstacles:
  - {family: sensor, instance: 1, position: [-8, 4.3], visible: 100}
  - {family: sensor, instance: 2, position: [-8, -4.3], visible: 100}
  - {family: sensor, instance: 3, position: [0, 0], visible: 100}
  - {family: sensor, instance: 4, position: [8, 4.5], visible: 100}
  - {family: sensor, instance: 5, position: [8, -4.1], visible: 100}
