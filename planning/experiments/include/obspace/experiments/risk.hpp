#pragma once
/// \file
/// Flight-level risk budgets (docs/planning.md, "Risk budgets"): making track certificates, the
/// nested ladder of levels each obstacle's spaces are scaled to, and the allocation of a scene's
/// budget D over its obstacles (the union bound: sum of (1 - a_i) <= D).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <obspace/collision/moving_obstacle.hpp>
#include <obspace/experiments/flight.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/experiments/track_certificate.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/runtime.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// What to calibrate: one pass over K fresh instances of the family serves every method (a
/// behavior instance fits its GMM once).
struct TrackCertifyConfig {
  std::string family;
  std::vector<std::string> methods{"nn"};
  std::map<std::string, MethodOptions> options;  ///< per method (none: its defaults)
  int samples = 100;                             ///< visible samples per space
  double base_alpha = 0.9;                       ///< the alpha each generator is asked for
  /// K; the highest level served is K / (K + 1) (999: 0.999).
  int calibration_instances = 999;
  TrackSchedule schedule;  ///< moving families: the scene's slices and the offsets covered
  std::uint64_t seed = 1;  ///< streams "certify/track-*" (never plan's or certify's)
  int threads = 0;         ///< 0: all cores; any count gives the same certificates
  /// The program's generators and worker-thread start (runtime.hpp; default: the classical ones).
  Runtime runtime{};
};

/// One track certificate per method, in config.methods' order. Instance k is
/// family->instance(streamSeed("certify/track-instance", seed, k)), its offset, visible samples
/// per slice and one true track from streams of its own. Throws InvalidInput for a bad
/// configuration (unknown family or method, a schedule on a static family, K < 19).
std::vector<TrackCertificate> certifyTracks(
    const TrackCertifyConfig& config, const std::function<void(const std::string&)>& progress = {});

/// Attaches a track certificate to every obstacle of its family for its method (checking the
/// generator identity the scene builds, the visible count and the schedule); returns how many.
/// Throws InvalidInput naming the scene, the obstacle and the file when one does not match or
/// none is of its family.
std::size_t applyTrackCertificate(Scene& scene, const TrackCertificate& certificate);

/// The default ladder: levels with risks 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001.
std::vector<double> defaultRiskLadder();

/// How a scene's risk budget is spent.
enum class Allocation { uniform, allocated };
std::string allocationName(Allocation a);

/// Levels with sum of (1 - a_i) = budget, all equal: a_i = 1 - budget / n.
std::vector<double> uniformLevels(std::size_t n, double budget);

/// An obstacle's spaces at level a: each slice's base space scaled by certificate.scaleAt(a).
MovingObstacle atLevel(const MovingObstacle& base, const TrackCertificate& certificate,
                       double level);

/// True if the timed path (straight space-time segments; a static scene: planar segments) keeps
/// the disc of the scene's separation radius clear of the obstacle's spaces.
bool pathClears(const Scene& scene, const MovingObstacle& obstacle,
                const std::vector<Waypoint>& path);

/// One planning attempt on the given spaces (seeded), the plan as flown or nothing.
using PlanFn = std::function<std::optional<std::vector<Waypoint>>(
    const std::vector<MovingObstacle>& spaces, std::uint64_t seed)>;

/// The allocation's result.
struct RiskAllocation {
  std::vector<double> levels;    ///< per obstacle
  double spent = 0.0;            ///< sum of (1 - level)
  std::vector<double> arrivals;  ///< [s] best arrival after each round (empty: never solved)
  int rounds = 0;                ///< planning attempts made
};

/// Iterative allocation from uniform levels: plan (plan(spaces, streamSeed("plan/risk-round",
/// seed, round))); keep the best plan so far (it stays clear: levels only move where it allows);
/// raise every obstacle to the highest ladder level the best plan clears; share the budget left
/// equally among the obstacles it cannot clear one ladder level higher (those that bind), down to
/// level `floor`; replan. When uniform levels give no plan, the second attempt plans with every
/// obstacle at the ladder's lowest level and keeps that plan, at the highest levels it clears, if
/// they fit the budget. Stops after `rounds` attempts, when a round improves the best arrival by
/// less than 1%, when nothing binds or when neither first attempt found a plan that fits.
/// Deterministic.
RiskAllocation allocateRisk(const Scene& scene, const std::vector<MovingObstacle>& base,
                            const std::vector<const TrackCertificate*>& certificates, double budget,
                            const std::vector<double>& ladder, int rounds, std::uint64_t seed,
                            const PlanFn& plan, double floor = 0.5);

}  // namespace obspace::experiments
