# motion_crossing with a fixed-wing ego: two aircraft-like obstacles (motion family) cross its
# corridor from opposite sides; it plans Dubins curves in (x, y, heading, t) with STRRTstar,
# minimising its arrival time, and flies them with L1 guidance.
name: motion_crossing_fw
alpha: 0.9
world: {x: [-1000, 1000], y: [-1000, 1000]}   # m
ego:
  start: [-900, 0]        # m
  goal: [900, 0]          # m
  model: fixed_wing
  speed: 40               # m/s: top speed
  min_speed: 25           # m/s: it cannot slow down further (no hovering)
  turn_radius: 150        # m: tightest turn at top speed (turn rate 0.27 rad/s)
  separation: 40          # m: required separation radius
  acceleration: 10        # m/s^2: the flight controller's limit
  goal_tolerance: 25      # m
time:
  horizon: 70             # s planned
  slice: 2.5              # s between obstacle-space slices
planner:
  name: STRRTstar
  iterations: 50000     # iterations per run (STRRTstar improves its arrival time until then)
  repetitions: 10
episodes: 100             # flights per solved plan
obstacles:
  - family: motion
    instance: 6           # heading 0.02 rad, 59 m/s, turning right
    position: [-250, -1300]
    rotation: 90          # flies north across the corridor
    time_offset: 3
    visible: 100
  - family: motion
    instance: 4           # heading -0.08 rad, 69 m/s, turning left
    position: [350, 1500]
    rotation: -90         # flies south across the corridor
    time_offset: 3
    visible: 100
