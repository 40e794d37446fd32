#pragma once
/// \file
/// Airspace scenes: thousands of small uncertain obstacles in a 10 km x 10 km area crossed by a
/// small fixed-wing UAV (docs/scale.md, "Airspace scenes"). The obstacles are sensor-family
/// instances (masts, parked or hovering drones seen through a noisy range sensor: a few metres of
/// spread), standing still and placed uniformly at random; the UAV flies from (-4500, 0) to
/// (4500, 0) m at 20-30 m/s with a 10 m separation and a 50 m turning radius.

#include <cstdint>
#include <string>

namespace obspace::planning {

/// The generator's parameters, with the defaults the recorded airspace results use (fixed before
/// anything was measured with them).
struct AirspaceConfig {
  int obstacles = 5000;                ///< sensor-family obstacles (1..100000)
  int visible = 100;                   ///< visible samples per obstacle space
  std::uint64_t iterations = 3000000;  ///< RRTConnect iterations per run
  int repetitions = 1;                 ///< planning runs per method
  int episodes = 20;                   ///< flights per solved plan
};

/// Airspace scene number `scene` (>= 1): the same YAML text for the same config and number on
/// every machine. Obstacles cover the whole area up to its edges (no free border to fly along);
/// no obstacle's position lies within 500 m of the ego's start or goal. Throws
/// InvalidInput for a config out of range.
std::string makeAirspaceScene(const AirspaceConfig& config, std::uint64_t scene);

}  // namespace obspace::planning
