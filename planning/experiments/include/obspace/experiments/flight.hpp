#pragma once
/// \file
/// Flying a plan in Box2D: the ego UAV is a dynamic body (zero gravity) that tracks the timed
/// path with a PD controller under an acceleration limit; the obstacles are kinematic bodies that
/// follow true realisations of their uncertainty. A loss of separation is any step at which the
/// ego's sensor fixture (a circle of the separation radius) touches an obstacle's true position.

#include <cstdint>
#include <vector>

#include <obspace/obstacle_space/polygon.hpp>

namespace obspace::planning {

/// A point of a timed path: position [m] at time [s].
struct Waypoint {
  Point2 p;
  double t;
};

/// A planar path flown at constant speed from time 0 (static scenes).
std::vector<Waypoint> timeAtSpeed(const std::vector<Point2>& path, double speed);

/// The ego and how it is flown.
struct FlightConfig {
  double separation = 1.0;    ///< [m] radius of the ego's sensor fixture
  double acceleration = 5.0;  ///< [m/s^2] limit of the commanded acceleration
  double bandwidth = 1.0;     ///< [rad/s] natural frequency of the critically damped PD loop
  double step = 0.05;         ///< [s] simulation step
  double goal_tolerance = 1.0;
  double settle = 30.0;  ///< [s] flown after the plan ends at most, to reach the goal
};

/// One obstacle's true motion in one episode: positions at times 0, dt, 2 dt, ... [m]; a single
/// position means the obstacle stands still.
struct ObstacleTrack {
  double dt = 1.0;
  std::vector<Point2> positions;
  /// Position at time t (linear between samples, held after the last).
  Point2 at(double t) const;
};

struct FlightResult {
  bool loss = false;                ///< Box2D reported the sensor fixture touching an obstacle
  double min_distance = 0.0;        ///< [m] smallest ego-obstacle distance over the flight
  double max_tracking_error = 0.0;  ///< [m] largest distance from the reference
  bool reached = false;             ///< ended within goal_tolerance of the goal
  double duration = 0.0;            ///< [s] flown
};

/// Flies the plan once against the given obstacle tracks (world frame).
FlightResult flyEpisode(const std::vector<Waypoint>& plan, const std::vector<ObstacleTrack>& tracks,
                        const FlightConfig& config);

/// Wilson score interval upper bound (95%, z = 1.96) of a rate of k events in n trials.
double wilsonUpper95(std::uint64_t k, std::uint64_t n);

}  // namespace obspace::planning
