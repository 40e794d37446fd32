#pragma once
/// \file
/// STRRTstar: an anytime planner that minimises arrival time in space-time, after ST-RRT*
/// (Grothe et al., ICRA 2022; OMPL 1.6's STRRTstar, which Debian's OMPL 1.5.2 lacks). The design
/// is ours, written from the paper's ideas:
/// - two trees: one forward in time from the start, one backward from goal states sampled at
///   times up to the current time bound (each goal-tree node inherits its root's arrival time);
/// - a time bound that grows in batches until the first solution: it starts at a factor
///   (time_bound_factor, 2) over the earliest possible arrival's duration, and each batch of
///   iterations without a solution multiplies the factor (time_bound_growth, 2); batch n lasts
///   batch_size x factor_n / factor_1 iterations, so iterations per second of bound stay the same;
/// - sampling inside the time bound: a state's time is drawn in the window a speed-bounded path
///   from the start and to the goal allows, so no sample is wasted on unreachable times;
/// - steering that respects the speed bounds: the new state's time is clamped so that the motion
///   to it is flown at a speed within [min, max] (forward for the start tree, backward for the
///   goal tree);
/// - choose-parent and rewiring in the goal tree: a node the backward extension adds hangs below
///   the reachable neighbour with the earliest arrival, and each of those neighbours that
///   arrives later and reaches the new node is hung below it, its subtree taking the earlier
///   arrival (new goal roots are not rewired: their own k-nearest query would cost more than it
///   gains, docs/planning.md; a node's cost in the start tree is its own time, so rewiring there
///   changes nothing);
/// - a direct try from every new start-tree node to the goal at top speed (the earliest arrival
///   from there), which finds the last leg of a time-optimal path without waiting for samples;
/// - anytime improvement: each connection that arrives earlier becomes the solution (also when
///   rewiring moves the solution's goal-tree part to an earlier root), the time bound shrinks to
///   it, and nodes that cannot lead to an earlier arrival are pruned (the lower bound t +
///   distance to goal / max speed only grows along a path, so whole subtrees go).
/// It runs until the termination condition, reporting each improvement to the problem definition
/// with its arrival time as cost (ArrivalTimeObjective).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/datastructures/NearestNeighbors.h>

#include <obspace/collision/spacetime.hpp>

#include <obspace/collision/planning_namespace.hpp>

namespace obspace::collision {

/// Arrival time as an OMPL optimisation objective: a motion costs its duration, so a path's
/// cost is its arrival time minus its start time (the start time is 0 in obspace's problems).
class ArrivalTimeObjective : public ompl::base::OptimizationObjective {
 public:
  ArrivalTimeObjective(const ompl::base::SpaceInformationPtr& si, SpaceTimeView view);
  ompl::base::Cost stateCost(const ompl::base::State* s) const override;
  ompl::base::Cost motionCost(const ompl::base::State* s1,
                              const ompl::base::State* s2) const override;

 private:
  SpaceTimeView view_;
};

/// What a holonomic ego flies where a timed path turns (flight.hpp's blendCorners): the velocity
/// change dv between the straight motions (a, ta) -> (b, tb) and (b, tb) -> (c, tc) is flown as a
/// parabola at constant acceleration over |dv| / acceleration seconds centred on tb. The blend fits
/// when it takes at most each motion's duration, and it strays at most |dv|^2 / (8 acceleration)
/// from the straight motions' position at the same time, so both motions must be clear with the
/// ego's disc grown by that stray plus `margin` (e.g. the chords of a sampled blend).
class CornerRule {
 public:
  /// True if the ego disc grown by margin [m] moving straight from (a, ta) to (b, tb) is clear.
  using Clear =
      std::function<bool(const Point2& a, double ta, const Point2& b, double tb, double margin)>;
  /// acceleration [m/s^2] > 0; margin [m] >= 0; clear must be callable.
  CornerRule(double acceleration, double margin, Clear clear);
  /// True if the corner at (b, tb) can be flown (ta < tb < tc). A straight continuation (dv = 0)
  /// needs no check.
  bool allows(const Point2& a, double ta, const Point2& b, double tb, const Point2& c,
              double tc) const;
  double acceleration() const { return acceleration_; }

 private:
  double acceleration_, margin_;
  Clear clear_;
};

/// The planner's settings, with their defaults.
struct STRRTstarConfig {
  /// Largest planar step [m] of one extension (0: 20% of the space's maximum extent).
  double range = 0.0;
  /// Chance that an iteration adds a goal-tree root instead of extending.
  double goal_bias = 0.05;
  /// Goal-tree neighbours considered when choosing a parent and rewiring, and tree nodes tried
  /// per connection.
  unsigned int neighbours = 8;
  /// Until the first solution, times are sampled below start time + this factor x the earliest
  /// possible arrival's duration (> 1; OMPL 1.6's time_bound_factor_initial).
  double time_bound_factor = 2.0;
  /// Each batch that ends without a solution multiplies the factor by this (> 1).
  double time_bound_growth = 2.0;
  /// Iterations of the first batch (>= 1); batch n has batch_size x factor_n / factor_1.
  unsigned int batch_size = 512;
  /// Rewire the goal tree: neighbours of a node the backward extension adds that arrive later
  /// are hung below it.
  bool rewire_goal_tree = true;
  /// Holonomic egos: every corner of every tree path and connection obeys this rule, so that each
  /// plan can be flown as planned with blended corners (none: corners are not checked; a view
  /// whose motions are not straight, e.g. Dubins, must leave it empty).
  std::optional<CornerRule> corners;
  /// With a corner rule: where and when the ego comes from, straight into the start state (a
  /// replan from a moving ego), so that the start's corner obeys the rule too (none: the start
  /// has no corner).
  std::optional<std::pair<Point2, double>> approach;
};

class STRRTstar : public ompl::base::Planner {
 public:
  /// The view reads states' positions and times; speeds: the ego's bounds along a motion (the
  /// motion validator enforces them as well).
  STRRTstar(const ompl::base::SpaceInformationPtr& si, SpaceTimeView view, SpeedBounds speeds,
            STRRTstarConfig config = {});
  ~STRRTstar() override;
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  void setup() override;
  void getPlannerData(ompl::base::PlannerData& data) const override;
  /// Arrival time [s] of the best solution so far (infinity without one).
  double bestArrival() const { return best_; }
  /// The bound [s] times are sampled below (the best arrival once there is one).
  double timeBound() const { return bound_; }
  /// Batches of the time bound started so far in this run (1 until the first growth).
  unsigned int batches() const { return batches_; }
  /// Goal-tree nodes hung below an earlier-arriving new node so far in this run.
  std::uint64_t rewires() const { return rewires_; }
  /// Seeds the planner's own random generator (goal bias, sample times).
  void setSeed(std::uint32_t seed);
  /// The settings, also OMPL parameters ("range", "goal_bias", "neighbours",
  /// "time_bound_factor_initial", "time_bound_factor_increase", "initial_batch_size" and
  /// "rewire_goal_tree" in params(), so an ompl::tools::Benchmark log records them); the setters
  /// throw InvalidInput out of range.
  const STRRTstarConfig& config() const { return config_; }
  void setRange(double range);
  double getRange() const { return config_.range; }
  void setGoalBias(double bias);
  double getGoalBias() const { return config_.goal_bias; }
  void setNeighbours(unsigned int k);
  unsigned int getNeighbours() const { return config_.neighbours; }
  void setTimeBoundFactor(double factor);
  double getTimeBoundFactor() const { return config_.time_bound_factor; }
  void setTimeBoundGrowth(double growth);
  double getTimeBoundGrowth() const { return config_.time_bound_growth; }
  void setBatchSize(unsigned int iterations);
  unsigned int getBatchSize() const { return config_.batch_size; }
  void setRewireGoalTree(bool rewire);
  bool getRewireGoalTree() const { return config_.rewire_goal_tree; }

 private:
  struct Motion;
  using Tree = std::unique_ptr<ompl::NearestNeighbors<Motion*>>;
  // One iteration's pieces (each short, see strrtstar.cpp).
  void addGoalRoot();
  bool sampleInBound(ompl::base::State* state);
  Motion* extend(bool forward, const ompl::base::State* target);
  /// The new node m, steered from near, timed within the speed bounds and added to its tree
  /// when its motion is valid (else null).
  Motion* extendForward(Motion* near, Motion* m);
  Motion* extendBackward(Motion* near, Motion* m);
  void tryConnect(Motion* fresh, bool forward);
  /// True if the motion from a start-tree node to a goal-tree node is valid and both its corners
  /// obey the corner rule.
  bool connects(const Motion* from_start, const Motion* to_goal) const;
  /// Tries the motion from a start-tree node straight to the goal at top speed; true if it
  /// improved the solution.
  bool directToGoal(Motion* from);
  void improve(Motion* from_start, Motion* to_goal);
  void prune();
  /// Hangs those of around (the k nearest of a node the backward extension added) that arrive
  /// later and reach it below it.
  void rewireGoalTree(Motion* fresh, const std::vector<Motion*>& around);
  /// Moves node below parent in the goal tree; its subtree takes parent's arrival.
  void reparent(Motion* node, Motion* parent);
  /// The time bound of the current batch (before the first solution).
  double batchBound() const;
  /// Counts one iteration of the current batch; at its end, grows the bound (no solution yet).
  void countBatchIteration();
  /// True if the corner at b between the motions a -> b and b -> c obeys config().corners (true
  /// where a or c is null: a path's ends are not corners).
  bool cornerAllowed(const ompl::base::State* a, const ompl::base::State* b,
                     const ompl::base::State* c) const;
  /// Earliest arrival [s] possible through a state (its time plus distance to go at top speed).
  double arrivalBound(const ompl::base::State* s) const;
  void freeTrees();
  /// The nearest-neighbour structure of a tree for this space (strrtstar.cpp says which).
  ompl::NearestNeighbors<Motion*>* makeNeighbours() const;

  SpaceTimeView view_;
  SpeedBounds speeds_;
  STRRTstarConfig config_;
  ompl::RNG rng_;
  ompl::base::StateSamplerPtr sampler_;
  Tree start_tree_, goal_tree_;
  std::vector<Motion*> all_;  // owned: every motion ever added in this run
  double best_;               // arrival time of the best solution [s]
  double bound_;              // times sampled are below this [s]
  // The time bound's batches (before the first solution).
  double factor_ = 0.0;        // the current batch's factor (0: batches not started)
  double batch_length_ = 0.0;  // iterations of the current batch
  double batch_used_ = 0.0;    // of which used
  unsigned int batches_ = 0;
  std::uint64_t rewires_ = 0;
  Motion* solution_start_ = nullptr;  // the best solution's connection (to_goal null: direct)
  Motion* solution_goal_ = nullptr;
  ompl::base::OptimizationObjectivePtr objective_;
};

}  // namespace obspace::collision
