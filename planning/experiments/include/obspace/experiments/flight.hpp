#pragma once
/// \file
/// Flying a plan in Box2D: the ego is a dynamic body (zero gravity) that tracks the timed path;
/// a holonomic ego with a velocity loop (the velocity that reaches the next reference position in
/// one step, plus position feedback) under an acceleration limit, a fixed-wing ego with L1
/// guidance (Park, Deyst and How 2004) aimed at the plan's position `lookahead` seconds ahead,
/// its speed commanded to reach that point in time, within its speed, turn-rate and
/// acceleration limits. The obstacles are kinematic bodies that follow true realisations of
/// their uncertainty. A loss of separation is any step at which the
/// ego's sensor fixture (a circle of the separation radius) touches an obstacle's true position.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include <obspace/obstacle_space/polygon.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// A point of a timed path: position [m] at time [s].
struct Waypoint {
  Point2 p;
  double t;
};

/// The position of a timed plan at time t (linear between waypoints, held at the ends).
Point2 planPosition(const std::vector<Waypoint>& plan, double t);

/// A planar path flown at constant speed from time 0 (static scenes).
std::vector<Waypoint> timeAtSpeed(const std::vector<Point2>& path, double speed);

/// A planar polyline timed for an acceleration-limited holonomic ego: it stops at every corner
/// and flies each segment with a trapezoidal speed profile (acceleration <= accel, speed <=
/// speed), so its velocity never jumps; sampled every dt seconds. The path itself is unchanged.
std::vector<Waypoint> timeRestToRest(const std::vector<Point2>& path, double speed, double accel,
                                     double dt);

/// A timed polyline made flyable for an acceleration-limited holonomic ego without changing when
/// it reaches its waypoints' neighbourhoods: each corner's velocity change dv becomes a parabolic
/// blend of constant acceleration (at most accel) over |dv| / accel seconds centred on the
/// corner, sampled every dt seconds (linear segments with parabolic blends). The blend strays
/// |dv|^2 / (8 accel) from the corner, so the result must be checked again against the obstacles
/// (PlanningProblem::pathFree). Empty when a blend does not fit in half of each neighbouring
/// segment.
std::optional<std::vector<Waypoint>> blendCorners(const std::vector<Waypoint>& plan, double accel,
                                                  double dt);

/// True if velocity `on` goes on at velocity `in` (within 1e-9 relative): no corner between them.
inline bool goesOnSteadily(const Point2& in, const Point2& on) {
  return (on - in).norm() <= 1e-9 * std::max(1.0, in.norm());
}

/// The same timed path without its interior waypoints where it goes on at the same velocity
/// (within 1e-9 relative): the motion is unchanged, and each corner's neighbouring motions are
/// whole, as blendCorners needs.
std::vector<Waypoint> withoutSteadyWaypoints(const std::vector<Waypoint>& plan);

/// Holonomic plans use this share of the ego's acceleration limit (static scenes' speed profiles,
/// moving scenes' corner blends), leaving the rest to the tracking loop.
inline constexpr double kProfileAccelShare = 0.8;

/// [m] How far the chords of a blend sampled every dt seconds stray from its parabolas at
/// acceleration accel: accel dt^2 / 8.
inline double chordStray(double accel, double dt) {
  return accel * dt * dt / 8.0;
}

/// Fixed-wing guidance looks ahead this share of the planned turn radius (L1 = 0.1 rho): on the
/// test plan (40 m/s, rho 187.5 m) 0.5 s of lookahead gives 1.1 m worst error, 1 s 4.8 m, 0.2 s
/// 3.0 m (too few control steps); corner cutting grows as (L1 / rho)^2.
inline constexpr double kLookaheadShare = 0.1;
/// Control steps per lookahead at least (fewer make the discrete loop oscillate).
inline constexpr double kLookaheadSteps = 8.0;

/// The ego and how it is flown.
struct FlightConfig {
  /// holonomic: a velocity loop on the reference (below); fixed-wing: L1 guidance to a timed
  /// virtual target (below) with forward speed in [min_speed, max_speed] and turn rate <=
  /// max_turn_rate.
  bool fixed_wing = false;
  double min_speed = 0.0;      ///< [m/s] fixed-wing
  double max_speed = 1.0;      ///< [m/s] fixed-wing
  double max_turn_rate = 1.0;  ///< [rad/s] fixed-wing: max_speed / turn_radius
  /// [s] fixed-wing: the virtual target is the plan's position this far ahead in time. Scenes
  /// use kLookaheadShare of the planned turn radius at top speed (flightConfig).
  double lookahead = 0.5;
  double separation = 1.0;    ///< [m] radius of the ego's sensor fixture
  double acceleration = 5.0;  ///< [m/s^2] limit of the commanded acceleration
  double bandwidth = 1.0;     ///< [1/s] holonomic: position feedback gain of the velocity loop
  double step = 0.05;         ///< [s] simulation step
  double goal_tolerance = 1.0;
  double settle = 30.0;  ///< [s] flown after the plan ends at most, to reach the goal
  /// [separations] An obstacle has a Box2D body only while its true position is within this
  /// distance of the ego (and keeps it until twice as far); elsewhere its body's motion is
  /// integrated with Box2D's own float operations, so the flight is bit for bit the one with every
  /// body present all along (docs/scale.md). The default leaves three steps at Box2D's largest
  /// translation (2 separations a step for each body) before any contact. <= 0: every obstacle
  /// has a body all flight.
  double activation = 16.0;
};

/// One obstacle's true motion in one episode: positions at times 0, dt, 2 dt, ... [m]; a single
/// position means the obstacle stands still.
struct ObstacleTrack {
  double dt = 1.0;
  std::vector<Point2> positions;
  /// [s] A moving obstacle that leaves (SceneObstacle::leaves) is out of the flight after this
  /// time: no body, no loss of separation, not in the nearest distance. Infinite: never leaves.
  double until = std::numeric_limits<double>::infinity();
  bool leaves() const { return std::isfinite(until); }
  /// Position at time t (linear between samples, held after the last).
  Point2 at(double t) const;
};

struct FlightResult {
  bool loss = false;                ///< Box2D reported the sensor fixture touching an obstacle
  double min_distance = 0.0;        ///< [m] smallest ego-obstacle distance over the flight
  double max_tracking_error = 0.0;  ///< [m] largest distance from the reference
  bool reached = false;             ///< ended within goal_tolerance of the goal
  double duration = 0.0;            ///< [s] flown
  double length = 0.0;              ///< [m] length of the flown curve
};

/// A closed loop's part of a flight (closed_loop.hpp): called at simulated times 0, period,
/// 2 period, ... while the ego flies, with the ego's position [m] and velocity [m/s] and every
/// obstacle's true position in the Box2D world (in track order, world frame [m]); what it
/// returns, if anything, is the plan flown from then on. A new plan should go on from the current
/// one's position at that time (the guidance follows it at once).
struct FlightHook {
  double period = 1.0;  ///< [s] > 0
  std::function<std::optional<std::vector<Waypoint>>(
      double t, const Point2& ego, const Point2& velocity, const std::vector<Point2>& truth)>
      tick;
};

/// Flies the plan once against the given obstacle tracks (world frame). track, when given,
/// receives the ego's flown position at every simulation step (from time 0). hook, when given,
/// may replace the plan in flight; then the tracking error is measured against the plan in force.
FlightResult flyEpisode(const std::vector<Waypoint>& plan, const std::vector<ObstacleTrack>& tracks,
                        const FlightConfig& config, std::vector<Waypoint>* track = nullptr,
                        const FlightHook* hook = nullptr);

/// Wilson score interval upper bound (95%, z = 1.96) of a rate of k events in n trials.
double wilsonUpper95(std::uint64_t k, std::uint64_t n);

}  // namespace obspace::experiments
