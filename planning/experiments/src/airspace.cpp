#include <obspace/experiments/airspace.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/scenarios/family.hpp>

#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>

namespace obspace::planning {
namespace {

// The airspace (docs/scale.md, "Airspace scenes").
constexpr double kWorld = 5000.0;  // m: x and y in [-kWorld, kWorld]
constexpr double kMargin = 0.0;    // m: obstacles up to the edge (no free border to fly along)
constexpr double kStartX = -4500.0, kGoalX = 4500.0;  // m, at y = 0
constexpr double kClear = 500.0;                      // m: no obstacle this near start or goal

std::string header(const AirspaceConfig& c, std::uint64_t scene) {
  std::ostringstream s;
  s << "# Airspace scene " << scene << " (obspace scene --airspace; docs/scale.md, \"Airspace "
    << "scenes\"): " << c.obstacles
    << " standing sensor-family obstacles placed uniformly at random in 10 km x 10 km, crossed "
       "by a small fixed-wing UAV.\n"
    << "name: airspace_" << c.obstacles << "_" << scene << "\n"
    << "alpha: 0.9\n"
    << "world: {x: [" << -kWorld << ", " << kWorld << "], y: [" << -kWorld << ", " << kWorld
    << "]}   # m\n"
    << "ego:\n"
    << "  start: [" << kStartX << ", 0]\n"
    << "  goal: [" << kGoalX << ", 0]\n"
    << "  model: fixed_wing\n"
    << "  speed: 30            # m/s: top speed\n"
    << "  min_speed: 20        # m/s\n"
    << "  turn_radius: 50      # m: at top speed\n"
    << "  separation: 10       # m\n"
    << "  acceleration: 6      # m/s^2\n"
    << "  goal_tolerance: 40   # m\n"
    << "time:\n"
    << "  horizon: 1200        # s (the straight line takes 300 s)\n"
    << "  slice: 1200          # s: a static scene, one space per obstacle\n"
    << "planner:\n"
    << "  name: RRTConnect\n"
    << "  iterations: " << c.iterations << "\n"
    << "  repetitions: " << c.repetitions << "\n"
    << "episodes: " << c.episodes << "\n"
    << "obstacles:\n";
  return s.str();
}

}  // namespace

std::string makeAirspaceScene(const AirspaceConfig& c, std::uint64_t scene) {
  if (c.obstacles < 1 || c.obstacles > 100000)
    throw InvalidInput("airspace scene: obstacles must be in [1, 100000]");
  if (c.visible < 10 || c.visible > 100000)
    throw InvalidInput("airspace scene: visible must be in [10, 100000]");
  if (c.iterations < 1 || c.repetitions < 1 || c.episodes < 0)
    throw InvalidInput("airspace scene: iterations and repetitions >= 1, episodes >= 0");
  if (scene < 1)
    throw InvalidInput("airspace scene: the scene number must be >= 1");
  scenarios::Rng rng(scenarios::streamSeed("airspace/scene", scene));
  std::uniform_real_distribution<double> pos(-kWorld + kMargin, kWorld - kMargin),
      angle(-180.0, 180.0);
  std::uniform_int_distribution<std::uint64_t> instance(1, 1000000000);
  std::ostringstream s;
  s << header(c, scene) << std::fixed;
  for (int k = 0; k < c.obstacles; ++k) {
    double x = 0.0, y = 0.0;
    do {
      x = pos(rng), y = pos(rng);
    } while (std::hypot(x - kStartX, y) < kClear || std::hypot(x - kGoalX, y) < kClear);
    const std::uint64_t id = instance(rng);
    const double rotation = angle(rng);
    s << "  - {family: sensor, instance: " << id << ", position: [" << std::setprecision(1) << x
      << ", " << y << "], rotation: " << std::setprecision(0) << rotation
      << ", visible: " << c.visible << "}\n";
  }
  return s.str();
}

}  // namespace obspace::planning
