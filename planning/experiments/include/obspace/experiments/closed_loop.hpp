#pragma once
/// \file
/// Closed loop (docs/planning.md, "Closed loop"): the ego observes the obstacles near it as it
/// flies, predicts each observed one from its observations, regenerates that obstacle's spaces
/// from the predictive samples, and replans from where its plan has it at a fixed period of
/// simulated time with an iteration budget, keeping the plan it flies while that stays valid and
/// is not beaten. Closed-loop spaces are uncertified: their coverage of the true tracks is
/// measured instead.

#include <cstdint>
#include <limits>
#include <vector>

#include <obspace/collision/moving_obstacle.hpp>
#include <obspace/experiments/flight.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/obstacle_space/samples.hpp>
#include <obspace/scenarios/family.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// The predictor's model of one placed obstacle: `particles` independent simulated flights of its
/// instance (Instance::realise), in the world frame, sampled every dt seconds of scene time from 0
/// to end (one position each for a static obstacle).
class TrackPool {
 public:
  TrackPool(const PlacedObstacle& obstacle, int particles, double dt, double end,
            std::uint64_t seed);
  std::size_t size() const { return flights_.size(); }
  bool moving() const { return flights_.front().positions.size() > 1; }
  /// Particle k's position at scene time t [m] (linear between samples, held past the end).
  Point2 at(std::size_t k, double t) const { return flights_[k].at(t); }
  /// Bytes a pool of these sizes holds (for the memory check before any is built).
  static double bytes(int particles, double dt, double end, bool moving);

 private:
  std::vector<ObstacleTrack> flights_;  // realiseTracks
};

/// One observation of an obstacle: scene time [s] and observed position [m].
struct Observation {
  double t = 0.0;
  Point2 z{0.0, 0.0};
};

/// Predictive samples and how many pool flights carried them.
struct Prediction {
  std::vector<PointMatrix> samples;  ///< per time, n rows [m]
  double effective_size = 0.0;       ///< (sum w)^2 / sum w^2 over the pool's flights
  double kernel = 0.0;               ///< [m/s] the velocity kernel used (0: no observation)
};

/// n samples of the obstacle's position at each of `times` (scene times at or after the last
/// observation), conditioned on the observations (time order) by importance weighting over the
/// pool with an offset model (docs/planning.md, "Closed loop"). With J the observations within
/// `window` seconds of the last (time t_last), flight k explains observation j as x_k(t_j) + b +
/// d (t_j - t_last) + noise: a flat position offset b and a velocity offset d ~ N(0, kernel^2)
/// per axis. Flight k is weighed by its marginal likelihood, and a sample is a flight drawn by
/// weight with (b, d) drawn from that flight's posterior, the same for all times. The kernel is
/// the smallest of 0.25, 0.5, ... 64 m/s that keeps min(n, pool / 2) effective flights. Without
/// observations: flights drawn uniformly, unshifted (the prior). Draws from rng.
Prediction predictObstacle(const TrackPool& pool, const std::vector<Observation>& observations,
                           const std::vector<double>& times, Eigen::Index n, double noise,
                           double window, scenarios::Rng& rng);

/// The obstacle over [t, its last slice] in local time (t becomes 0): its cross-section at t (the
/// Minkowski blend of the two slices about t, part by part as the planner joins them) and every
/// later slice, shifted by -t. A static obstacle is returned as it is.
MovingObstacle cutAt(const MovingObstacle& obstacle, double t);

/// What one closed-loop flight did.
struct ClosedLoopFlight {
  FlightResult flight;
  int replans = 0;    ///< planner runs
  int adopted = 0;    ///< new plans flown
  int triggered = 0;  ///< replans brought forward because the plan in force became invalid
  int stuck = 0;      ///< ticks at which the plan in force was invalid and no new plan was found
  int refused = 0;  ///< predictions a learned model refused (its fit check): open-loop spaces used
  std::vector<double> latency_ms;  ///< per replan: prediction, spaces and planning [ms]
  /// Slices of observed obstacles' predicted spaces (every slice of every tick's prediction), and
  /// those holding the obstacle's true position at the slice's time.
  std::uint64_t checked = 0, covered = 0;
};

/// What every closed-loop flight of one method shares: the scene, the method's generators and
/// open-loop spaces (kept for obstacles not observed yet), and each obstacle's pool.
struct ClosedLoopContext {
  const Scene* scene = nullptr;  ///< closedLoop() true
  const GeneratorSet* generators = nullptr;
  std::size_t method = 0;
  const std::vector<MovingObstacle>* open_spaces = nullptr;  ///< per obstacle
  const std::vector<TrackPool>* pools = nullptr;             ///< per obstacle
};

/// The pools of a closed-loop scene's obstacles (streams "closed/pool" (seed, obstacle)), after a
/// memory check.
std::vector<TrackPool> makeTrackPools(const Scene& scene,
                                      const std::vector<PlacedObstacle>& obstacles,
                                      std::uint64_t seed);

/// Flies `plan` closed loop against one episode's true tracks: observations every 1 / rate
/// seconds (noise from stream "closed/observe" (seed)), the observed obstacles' spaces
/// regenerated at each of them, and a replan every `period` seconds or at once when the plan in
/// force meets a space (planner seeds "closed/planner" (seed, replan)). Deterministic for a seed.
/// record and track, when given, receive every tick and the ego's flown position at every step;
/// *final_plan the plan in force at the end.
ClosedLoopFlight flyClosedLoop(const ClosedLoopContext& context, const std::vector<Waypoint>& plan,
                               const std::vector<ObstacleTrack>& truth, std::uint64_t seed,
                               std::vector<ClosedLoopTick>* record = nullptr,
                               std::vector<Waypoint>* track = nullptr,
                               std::vector<Waypoint>* final_plan = nullptr);

/// The closed-loop flights of one plan, pooled.
struct ClosedLoopSummary {
  std::uint64_t flights = 0, losses = 0, reached = 0;
  double min_distance = std::numeric_limits<double>::infinity();  ///< [m] (infinity: no flights)
  double max_tracking_error = 0.0;                                ///< [m] against the plan in force
  std::uint64_t untracked = 0;  ///< flights whose tracking error passed kTrackingLimit
  double arrival_sum = 0.0, arrival_sq = 0.0;  ///< [s] flown until within the goal tolerance
  double length_sum = 0.0;                     ///< [m] flown
  std::uint64_t replans = 0, adopted = 0, triggered = 0, stuck = 0, refused = 0;
  std::uint64_t checked = 0, covered = 0;
  std::vector<double> latency_ms;  ///< every replan's, in flight order
};

/// Flies the plan closed loop against every episode (flight e seeded streamSeed("closed/flight",
/// seed, e)) on `workers`; the same result on any thread count.
ClosedLoopSummary flyClosedLoops(const ClosedLoopContext& context,
                                 const std::vector<Waypoint>& plan,
                                 const std::vector<std::vector<ObstacleTrack>>& episodes,
                                 std::uint64_t seed, const Workers& workers);

}  // namespace obspace::experiments
