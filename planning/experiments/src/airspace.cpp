#include <obspace/experiments/airspace.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/scenarios/family.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>

namespace obspace::experiments {
namespace {

// The airspace (docs/scale.md, "Airspace scenes").
constexpr double kWorld = 5000.0;  // m: x and y in [-kWorld, kWorld]
constexpr double kMargin = 0.0;    // m: obstacles up to the edge (no free border to fly along)
constexpr double kStartX = -4500.0, kGoalX = 4500.0;   // m, at y = 0
constexpr double kSeparation = 10.0;                   // m: the ego's
constexpr double kClear = 500.0;                       // m: no obstacle this near start or goal
constexpr std::uint64_t kIterations = 3000000;         // planar RRTConnect, per run
constexpr std::uint64_t kAircraftIterations = 300000;  // space-time STRRTstar, per run
constexpr double kSpaceRadius = 5.0;  // m: a sensor-family space's size, rounded up (20-30 m^2)

// The planner's range [m]: the mean free path of a straight extension among the standing
// obstacles, area / (obstacles x 2 (separation + kSpaceRadius)), to 10 m (an extension of that
// length is clear with chance about 1/e), at most 2 km (a fifth of the area's side).
double airspaceRange(int obstacles, double separation) {
  const double area = 4.0 * kWorld * kWorld;
  const double path = area / (obstacles * 2.0 * (separation + kSpaceRadius));
  return std::min(2000.0, 10.0 * std::round(path / 10.0));
}

std::string header(const AirspaceConfig& c, std::uint64_t scene) {
  std::ostringstream s;
  s << "# Airspace scene " << scene << " (obspace scene --airspace; docs/scale.md, \"Airspace "
    << "scenes\"): " << c.obstacles
    << " standing sensor-family obstacles placed uniformly at random in 10 km x 10 km";
  if (c.aircraft > 0)
    s << " and " << c.aircraft << " moving aircraft (motion family) that leave within "
      << c.leaves_min << "-" << c.leaves_max << " s";
  s << ", crossed by a small fixed-wing UAV.\n"
    << "name: airspace_" << c.obstacles << "_";
  if (c.aircraft > 0)
    s << c.aircraft << "ac_";
  s << scene << "\n"
    << "alpha: 0.9\n"
    << "world: {x: [" << -kWorld << ", " << kWorld << "], y: [" << -kWorld << ", " << kWorld
    << "]}   # m\n"
    << "ego:\n"
    << "  start: [" << kStartX << ", 0]\n"
    << "  goal: [" << kGoalX << ", 0]\n"
    << "  model: fixed_wing\n"
    << "  speed: 30            # m/s: top speed\n"
    << (c.aircraft > 0 ? "  min_speed: 27        # m/s: speed steps within the tracking limit\n"
                       : "  min_speed: 20        # m/s\n")
    << "  turn_radius: 50      # m: at top speed\n"
    << "  separation: " << kSeparation << "       # m\n"
    << "  acceleration: 6      # m/s^2\n"
    << "  goal_tolerance: 40   # m\n"
    << "time:\n"
    << (c.aircraft > 0 ? "  horizon: 600         # s (the straight line takes 300-450 s)\n"
                       : "  horizon: 1200        # s (the straight line takes 300 s)\n")
    << (c.aircraft > 0
            ? "  slice: " + std::to_string(static_cast<int>(c.slice)) +
                  "            # s: the aircraft's slices (standing obstacles: one space)\n"
            : std::string("  slice: 1200          # s: a static scene, one space per "
                          "obstacle\n"))
    << "planner:\n"
    << "  name: " << (c.aircraft > 0 ? "STRRTstar" : "RRTConnect") << "\n"
    << "  iterations: "
    << (c.iterations > 0 ? c.iterations
        : c.aircraft > 0 ? kAircraftIterations
                         : kIterations)
    << "\n";
  s << "  range: " << airspaceRange(c.obstacles, kSeparation)
    << "          # m: the standing obstacles' mean free path\n"
    << "  repetitions: " << c.repetitions << "\n"
    << "episodes: " << c.episodes << "\n";
  if (c.aircraft > 0)  // only the aircraft slices a plan can meet, nn batched (docs/scale.md)
    s << "spaces: {cull: reachable, batch: true}\n";
  s << "obstacles:\n";
  return s.str();
}

// The moving aircraft: motion-family instances observed at time 0 (3 s into their own flights),
// anchored uniformly at random at least kAircraftClear from the start, heading anywhere, each
// leaving the ego's altitude band at a time drawn in [leaves_min, leaves_max].
std::string aircraftYaml(const AirspaceConfig& c, std::uint64_t scene) {
  scenarios::Rng rng(scenarios::streamSeed("airspace/aircraft", scene));
  std::uniform_real_distribution<double> pos(-kWorld, kWorld), angle(-180.0, 180.0),
      leaves(c.leaves_min, c.leaves_max);
  std::uniform_int_distribution<std::uint64_t> instance(1, 1000000000);
  std::ostringstream s;
  s << std::fixed;
  for (int k = 0; k < c.aircraft; ++k) {
    double x = 0.0, y = 0.0;
    do {
      x = pos(rng), y = pos(rng);
    } while (std::hypot(x - kStartX, y) < kAircraftClear);
    const std::uint64_t id = instance(rng);
    const double rotation = angle(rng), leave = leaves(rng);
    s << "  - {family: motion, instance: " << id << ", position: [" << std::setprecision(1) << x
      << ", " << y << "], rotation: " << std::setprecision(0) << rotation
      << ", time_offset: 3, leaves: " << std::setprecision(1) << leave << ", visible: " << c.visible
      << "}\n";
  }
  return s.str();
}

}  // namespace

std::string makeAirspaceScene(const AirspaceConfig& c, std::uint64_t scene) {
  if (c.obstacles < 1 || c.obstacles > 100000)
    throw InvalidInput("airspace scene: obstacles must be in [1, 100000]");
  if (c.visible < 10 || c.visible > 100000)
    throw InvalidInput("airspace scene: visible must be in [10, 100000]");
  if (c.repetitions < 1 || c.episodes < 0)
    throw InvalidInput("airspace scene: repetitions >= 1, episodes >= 0");
  if (scene < 1)
    throw InvalidInput("airspace scene: the scene number must be >= 1");
  if (c.aircraft < 0 || c.aircraft > 2000)
    throw InvalidInput("airspace scene: aircraft must be in [0, 2000]");
  if (!(c.leaves_min > 0.0) || !(c.leaves_max >= c.leaves_min) || !(c.leaves_max < 600.0))
    throw InvalidInput(
        "airspace scene: aircraft leave at 0 < leaves_min <= leaves_max < 600 s (the horizon)");
  if (!(c.slice >= 1.0 && c.slice <= 60.0) || c.slice != std::floor(c.slice))
    throw InvalidInput("airspace scene: the aircraft's slice must be a whole 1-60 s");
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
  s << aircraftYaml(c, scene);
  return s.str();
}

}  // namespace obspace::experiments
