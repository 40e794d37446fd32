#pragma once
/// \file
/// Runs a scene end to end: obstacle spaces from each method's generator over the visible samples,
/// the same OMPL planner with the same seeds for every method (through ompl::tools::Benchmark, so
/// the runs also come out as an OMPL benchmark log), and Box2D flights of every solved plan
/// against fresh realisations of the obstacles.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <obspace/obstacle_space/samples.hpp>
#include <obspace/planning/flight.hpp>
#include <obspace/planning/moving_obstacle.hpp>
#include <obspace/planning/scene.hpp>

namespace obspace::planning {

struct PlanOptions {
  std::vector<std::string> methods{"nn", "bb", "ilp", "optimal", "gauss"};
  int repetitions = 0;  ///< planning runs per method (0: the scene's)
  int episodes = -1;    ///< flights per solved plan (-1: the scene's)
  std::uint64_t seed = 1;
  int threads = 2;  ///< flight threads
  /// Progress lines (for stderr); may be empty.
  std::function<void(const std::string&)> progress;
};

/// One method's results over all repetitions.
struct MethodResult {
  std::string method;
  int runs = 0, solved = 0;
  double path_length_mean = 0.0, path_length_std = 0.0;  ///< [m] planar length of solved plans
  double plan_ms_mean = 0.0;                             ///< planner time per run [ms]
  double checks_per_second = 0.0;  ///< state validity checks per second of planning
  double motion_checks_per_second = 0.0;
  std::uint64_t flights = 0, losses = 0;  ///< episodes flown and those with a loss of separation
  double los_rate = 0.0, los_upper95 = 1.0;
  double min_distance = 0.0;                 ///< [m] closest ego-obstacle distance over all flights
  double max_tracking_error = 0.0;           ///< [m]
  double space_area_mean = 0.0;              ///< [m^2] mean area of this method's obstacle spaces
  std::vector<MovingObstacle> spaces;        ///< per obstacle
  std::vector<std::vector<Waypoint>> paths;  ///< solved plans (timed, world frame)
};

struct PlanReport {
  Scene scene;
  bool moving = false;                                     ///< planned in (x, y, t)
  std::vector<double> times;                               ///< slice times [s] (moving scenes)
  std::vector<std::vector<PointMatrix>> visible;           ///< per obstacle, per slice, world frame
  std::vector<std::vector<ObstacleTrack>> example_tracks;  ///< a few episodes, per obstacle
  std::vector<MethodResult> rows;
  std::string ompl_log;  ///< ompl::tools::Benchmark's log of every run
};

/// Runs the scene; throws InvalidInput for an unknown method or a model that cannot serve.
PlanReport runScene(const Scene& scene, const PlanOptions& options);

}  // namespace obspace::planning
