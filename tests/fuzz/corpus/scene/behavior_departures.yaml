# An ego UAV crosses the departure corridor of a runway whose traffic follows three SIDs
# (behavior family: a GMR predictor over the route mixture). Planned in (x, y, t).
name: behavior_departures
alpha: 0.9
world: {x: [-1000, 9000], y: [-5000, 5000]}   # m
ego:
  start: [5000, -4500]    # m
  goal: [5000, 4500]      # m
  speed: 90               # m/s: the planner's speed bound and the cruise speed flown
  separation: 150         # m: required separation radius
  acceleration: 8         # m/s^2: the flight controller's limit
  goal_tolerance: 80      # m
time:
  horizon: 130            # s planned
  slice: 5                # s between obstacle-space slices
planner:
  name: STRRTstar
  iterations: 200000    # iterations per run (STRRTstar improves its arrival time until then)
  repetitions: 10
episodes: 100             # flights per solved plan
obstacles:
  - family: behavior
    instance: 3           # runway heading 33 deg, three SIDs turning right, straight, left
    position: [0, 0]      # the runway threshold
    rotation: -33.25      # runway heading east
    time_offset: 15       # the departure took off 15 s before scene time 0
    visible: 100
