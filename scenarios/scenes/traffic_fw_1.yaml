# Traffic scene 1 (obspace scene --traffic; docs/planning.md, "Traffic scenes"): 3 aircraft (motion family) and 1 departure(s) (behavior family) whose predicted means cross the ego's corridor within 3 s of the ego's nominal time there.
name: traffic_fw_1
alpha: 0.9
world: {x: [-5000, 5000], y: [-5000, 5000]}   # m
ego:
  start: [-4500, 0]
  goal: [4500, 0]
  model: fixed_wing
  min_speed: 60
  turn_radius: 700
  speed: 90
  separation: 150
  acceleration: 8
  goal_tolerance: 80
time:
  horizon: 140
  slice: 5
planner:
  name: STRRTstar
  iterations: 100000
  repetitions: 5
episodes: 20
obstacles:
  - family: motion
    instance: 95266
    position: [-2872.54, 1358.38]
    rotation: -78.83
    time_offset: 3.00
    visible: 100   # predicted mean crosses x = -2749 m at t = 18.1 s, heading -102 deg
  - family: motion
    instance: 52008
    position: [6689.37, -2086.11]
    rotation: -133.21
    time_offset: 3.00
    visible: 100   # predicted mean crosses x = 2930 m at t = 83.8 s, heading 71 deg
  - family: motion
    instance: 73922
    position: [704.18, 2239.11]
    rotation: 122.85
    time_offset: 3.00
    visible: 100   # predicted mean crosses x = -349 m at t = 45.2 s, heading -68 deg
  - family: behavior
    instance: 68297
    position: [3114.08, -3615.26]
    rotation: 125.08
    time_offset: 2.91
    visible: 100   # predicted mean crosses x = 447 m at t = 52.1 s, heading 115 deg
