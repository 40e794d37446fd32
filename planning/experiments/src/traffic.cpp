#include <obspace/experiments/flight.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/experiments/traffic.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>

#include <Eigen/Geometry>

namespace obspace::experiments {
namespace {

// The airspace every traffic scene shares (docs/planning.md, "Traffic scenes").
constexpr double kWorld = 5000.0;                     // m: x and y in [-kWorld, kWorld]
constexpr double kStartX = -4500.0, kGoalX = 4500.0;  // m, at y = 0
constexpr double kSpeed = 90.0;                       // m/s: the ego's top speed
constexpr double kHorizon = 140.0;                    // s
constexpr double kMotionOffset = 3.0;                 // s: aircraft predicted from 3 s of lead on
constexpr double kMaxDepartureOffset = 10.0;          // s: time_offset + horizon <= 150 s
constexpr int kMeanSamples = 1000;                    // draws for an obstacle's predicted mean
constexpr int kAttempts = 50;                         // draws of one obstacle before giving up

double uniform(scenarios::Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// One obstacle of a traffic scene: where its predicted mean crosses the corridor and when.
struct Crossing {
  std::string family;
  std::uint64_t instance = 0;
  double x = 0.0, t = 0.0, heading = 0.0, time_offset = 0.0;
  Point2 position{0.0, 0.0};
  double rotation = 0.0;  // rad
};

Point2 meanAt(const scenarios::Instance& instance, double lead, std::uint64_t seed) {
  scenarios::Rng rng(scenarios::streamSeed("traffic/mean", seed));
  return instance.sampleAt(lead, kMeanSamples, rng).colwise().mean().transpose();
}

// Draws an obstacle's crossing and places its instance (built into `keep`) so that its predicted
// mean is at (x, 0) at scene time t, moving along `heading`.
Crossing drawCrossing(const TrafficConfig& c, const std::string& family,
                      scenarios::InstancePtr& keep, scenarios::Rng& rng) {
  Crossing x;
  x.family = family;
  x.instance = std::uniform_int_distribution<std::uint64_t>(1, 100000)(rng);
  x.x = uniform(rng, -c.corridor, c.corridor);
  x.t = trafficNominalTime(x.x) + uniform(rng, -c.window, c.window);
  const double side = uniform(rng, 0.0, 1.0) < 0.5 ? 1.0 : -1.0;  // flies north (+1) or south
  x.heading = side * std::numbers::pi / 2.0 + uniform(rng, -c.skew, c.skew);
  x.time_offset = family == "motion" ? kMotionOffset : uniform(rng, 0.0, kMaxDepartureOffset);
  keep = scenarios::makeFamily(family)->instance(x.instance);
  const double lead = x.time_offset + x.t;
  const Point2 mean = meanAt(*keep, lead, x.instance);
  const Point2 along =
      meanAt(*keep, lead + 2.0, x.instance) - meanAt(*keep, lead - 2.0, x.instance);
  x.rotation = std::remainder(x.heading - std::atan2(along.y(), along.x()), 2.0 * std::numbers::pi);
  const Eigen::Rotation2D<double> R(x.rotation);
  x.position = Point2(x.x, 0.0) - R * (mean - keep->anchor());
  return x;
}

std::string obstacleYaml(const Crossing& x, int visible) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2);
  s << "  - family: " << x.family << "\n"
    << "    instance: " << x.instance << "\n"
    << "    position: [" << x.position.x() << ", " << x.position.y() << "]\n"
    << "    rotation: " << x.rotation * 180.0 / std::numbers::pi << "\n"
    << "    time_offset: " << x.time_offset << "\n"
    << "    visible: " << visible << "   # predicted mean crosses x = " << std::setprecision(0)
    << x.x << " m at t = " << std::setprecision(1) << x.t << " s, heading " << std::setprecision(0)
    << x.heading * 180.0 / std::numbers::pi << " deg\n";
  return s.str();
}

std::string headerYaml(const TrafficConfig& c, std::uint64_t scene) {
  std::ostringstream s;
  s << "# Traffic scene " << scene << " (obspace scene --traffic; docs/planning.md, \"Traffic "
    << "scenes\"): " << c.aircraft << " aircraft (motion family) and " << c.departures
    << " departure(s) (behavior family) whose predicted means cross the ego's corridor within "
    << c.window << " s of the ego's nominal time there.\n";
  s << "name: traffic_" << (c.fixed_wing ? "fw_" : "") << scene << "\n"
    << "alpha: 0.9\n"
    << "world: {x: [" << -kWorld << ", " << kWorld << "], y: [" << -kWorld << ", " << kWorld
    << "]}   # m\n"
    << "ego:\n"
    << "  start: [" << kStartX << ", 0]\n"
    << "  goal: [" << kGoalX << ", 0]\n";
  if (c.fixed_wing) {
    s << "  model: fixed_wing\n"
      << "  min_speed: 60\n"
      << "  turn_radius: 700\n";
  }
  s << "  speed: " << kSpeed << "\n"
    << "  separation: 150\n"
    << "  acceleration: 8\n"
    << "  goal_tolerance: 80\n"
    << "time:\n"
    << "  horizon: " << kHorizon << "\n"
    << "  slice: 5\n"
    << "planner:\n"
    << "  name: STRRTstar\n"
    << "  iterations: " << c.iterations << "\n"
    << "  repetitions: " << c.repetitions << "\n"
    << "episodes: " << c.episodes << "\n"
    << "obstacles:\n";
  return s.str();
}

void checkConfig(const TrafficConfig& c, std::uint64_t scene) {
  if (scene < 1)
    throw InvalidInput("traffic: scene numbers start at 1");
  if (c.aircraft < 0 || c.aircraft > 8 || c.departures < 0 || c.departures > 4 ||
      c.aircraft + c.departures < 1)
    throw InvalidInput("traffic: 0-8 aircraft and 0-4 departures, at least one obstacle");
  if (!(c.window >= 0.0 && c.window <= 30.0))
    throw InvalidInput("traffic: the timing window must be in [0, 30] s");
  if (!(c.corridor > 0.0 && c.corridor <= 4000.0))
    throw InvalidInput("traffic: the corridor half-length must be in (0, 4000] m");
  if (!(c.skew >= 0.0 && c.skew <= 1.2))
    throw InvalidInput("traffic: the crossing skew must be in [0, 1.2] rad");
  if (c.visible < 10 || c.visible > 100000 || c.iterations < 1 || c.repetitions < 1 ||
      c.episodes < 0)
    throw InvalidInput(
        "traffic: visible 10-100000, iterations and repetitions >= 1, episodes >= 0");
}

}  // namespace

double trafficNominalTime(double x) {
  return (x - kStartX) / kSpeed;
}

TrafficScene makeTrafficScene(const TrafficConfig& c, std::uint64_t scene) {
  checkConfig(c, scene);
  const std::string header = headerYaml(c, scene);
  TrafficScene out;
  std::string obstacles;
  for (int k = 0; k < c.aircraft + c.departures; ++k) {
    const std::string family = k < c.aircraft ? "motion" : "behavior";
    for (int attempt = 0;; ++attempt) {
      if (attempt == kAttempts)
        throw InvalidInput("traffic: scene " + std::to_string(scene) +
                           ": no placement of obstacle " + std::to_string(k) +
                           " keeps clear of the ego's start and goal");
      scenarios::Rng rng(scenarios::streamSeed("traffic/obstacle", scene,
                                               static_cast<std::uint64_t>(k),
                                               static_cast<std::uint64_t>(attempt)));
      scenarios::InstancePtr keep;
      const Crossing x = drawCrossing(c, family, keep, rng);
      const std::string text = obstacleYaml(x, c.visible);
      // The scene's own checks on this obstacle alone (its central region clear of the ego's
      // start and goal), on the instance just built.
      Scene alone = parseScene(header + text, "traffic scene " + std::to_string(scene));
      alone.obstacles.front().built = keep;
      try {
        buildSceneObstacles(alone);
      } catch (const InvalidInput&) {
        continue;
      }
      obstacles += text;
      out.crossings.push_back({x.family, x.x, x.t, x.heading});
      out.instances.push_back(keep);
      break;
    }
  }
  out.yaml = header + obstacles;
  return out;
}

double studentT975(int df) {
  static constexpr double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                      2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                      2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                      2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1)
    throw InvalidInput("Student t needs at least one degree of freedom");
  if (df <= 30)
    return kTable[df - 1];
  return 1.960 + 2.4 / df;  // within 0.003 of the quantile above 30
}

std::vector<SweepMethod> summariseSweep(const std::vector<std::vector<MethodResult>>& rows,
                                        const std::vector<std::uint64_t>& numbers,
                                        const std::string& reference) {
  if (rows.empty() || rows.size() != numbers.size())
    throw InvalidInput("sweep: one row set per scene number");
  const std::vector<MethodResult>& first = rows.front();
  std::size_t ref = first.size();
  for (std::size_t m = 0; m < first.size(); ++m)
    if (first[m].method == reference)
      ref = m;
  if (ref == first.size())
    throw InvalidInput("sweep: the reference method '" + reference + "' is not among the methods");
  std::vector<SweepMethod> out(first.size());
  for (std::size_t m = 0; m < first.size(); ++m) {
    SweepMethod& o = out[m];
    o.method = first[m].method;
    std::vector<double> ratios;
    for (std::size_t s = 0; s < rows.size(); ++s) {
      const MethodResult& r = rows[s].at(m);
      const MethodResult& b = rows[s].at(ref);
      o.runs += r.runs;
      o.solved += r.solved;
      o.flights += r.flights;
      o.losses += r.losses;
      o.not_flyable += r.not_flyable;
      if (b.solved - r.solved > o.worst_solve_deficit) {
        o.worst_solve_deficit = b.solved - r.solved;
        o.worst_solve_scene = numbers[s];
      }
      if (r.solved > 0 && b.solved > 0) {
        const double ratio = r.arrival_time_mean / b.arrival_time_mean;
        if (ratios.empty() || ratio > o.ratio_worst) {
          o.ratio_worst = ratio;
          o.worst_ratio_scene = numbers[s];
        }
        ratios.push_back(ratio);
      }
    }
    o.los_upper95 = wilsonUpper95(o.losses, o.flights);
    o.ratio_scenes = static_cast<int>(ratios.size());
    if (ratios.empty())
      continue;
    double sum = 0.0, sq = 0.0;
    for (double x : ratios)
      sum += x;
    o.ratio_mean = sum / static_cast<double>(ratios.size());
    for (double x : ratios)
      sq += (x - o.ratio_mean) * (x - o.ratio_mean);
    if (ratios.size() >= 2) {
      const double n = static_cast<double>(ratios.size());
      const double half = studentT975(static_cast<int>(ratios.size()) - 1) *
                          std::sqrt(sq / (n - 1.0)) / std::sqrt(n);
      o.ratio_lo = o.ratio_mean - half;
      o.ratio_hi = o.ratio_mean + half;
    } else {
      o.ratio_lo = o.ratio_hi = o.ratio_mean;
    }
  }
  return out;
}

}  // namespace obspace::experiments
