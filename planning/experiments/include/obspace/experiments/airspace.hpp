#pragma once
/// \file
/// Airspace scenes: thousands of small uncertain obstacles in a 10 km x 10 km area crossed by a
/// small fixed-wing UAV (docs/scale.md, "Airspace scenes"). The obstacles are sensor-family
/// instances (masts, parked or hovering drones seen through a noisy range sensor: a few metres of
/// spread), standing still and placed uniformly at random; the UAV flies from (-4500, 0) to
/// (4500, 0) m at 20-30 m/s with a 10 m separation and a 50 m turning radius. Optionally, moving
/// aircraft as well (motion family, observed at time 0, each leaving the ego's altitude band
/// 30-120 s later: SceneObstacle::leaves); the scene then plans in space-time.

#include <cstdint>
#include <string>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// The generator's parameters, with the defaults the recorded airspace results use (fixed before
/// anything was measured with them).
struct AirspaceConfig {
  int obstacles = 5000;  ///< sensor-family obstacles (1..100000)
  int visible = 100;     ///< visible samples per obstacle space
  /// Planner iterations per run; 0: the scene's default, 3,000,000 for the planar RRTConnect of a
  /// scene without aircraft and 300,000 for the space-time STRRTstar of one with them.
  std::uint64_t iterations = 0;
  int repetitions = 1;  ///< planning runs per method
  int episodes = 20;    ///< flights per solved plan
  /// Moving aircraft (motion family, 0..2000; 0: a static scene as before), placed uniformly at
  /// random at least kAircraftClear from the ego's start, each leaving at a time drawn uniformly
  /// in [leaves_min, leaves_max] s; space-time slices every `slice` seconds.
  int aircraft = 0;
  double leaves_min = 10.0;  ///< [s] > 0
  double leaves_max = 30.0;  ///< [s] >= leaves_min, below the scene's horizon
  double slice = 10.0;       ///< [s] between the aircraft's space-time slices
};

/// [m] No aircraft's anchor lies this near the ego's start.
inline constexpr double kAircraftClear = 2000.0;

/// Airspace scene number `scene` (>= 1): the same YAML text for the same config and number on
/// every machine. Obstacles cover the whole area up to its edges (no free border to fly along);
/// no obstacle's position lies within 500 m of the ego's start or goal. The standing obstacles do
/// not depend on the aircraft count. Throws InvalidInput for a config out of range.
std::string makeAirspaceScene(const AirspaceConfig& config, std::uint64_t scene);

}  // namespace obspace::experiments
