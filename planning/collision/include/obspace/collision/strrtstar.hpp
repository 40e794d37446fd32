#pragma once
/// \file
/// STRRTstar: an anytime planner that minimises arrival time in space-time, after ST-RRT*
/// (Grothe et al., ICRA 2022; OMPL 1.6's STRRTstar, which Debian's OMPL 1.5.2 lacks). The design
/// is ours, written from the paper's ideas:
/// - two trees: one forward in time from the start, one backward from goal states sampled at
///   times up to the current time bound (each goal-tree node inherits its root's arrival time);
/// - sampling inside the time bound: a state's time is drawn in the window a speed-bounded path
///   from the start and to the goal allows, so no sample is wasted on unreachable times;
/// - steering that respects the speed bounds: the new state's time is clamped so that the motion
///   to it is flown at a speed within [min, max] (forward for the start tree, backward for the
///   goal tree);
/// - choose-parent in the goal tree: a new goal-tree node hangs below the reachable neighbour
///   with the earliest arrival (a node's cost in the start tree is its own time, so rewiring there
///   changes nothing);
/// - a direct try from every new start-tree node to the goal at top speed (the earliest arrival
///   from there), which finds the last leg of a time-optimal path without waiting for samples;
/// - anytime improvement: each connection that arrives earlier becomes the solution, the time
///   bound shrinks to it, and nodes that cannot lead to an earlier arrival are pruned (the lower
///   bound t + distance to goal / max speed only grows along a path, so whole subtrees go).
/// It runs until the termination condition, reporting each improvement to the problem definition
/// with its arrival time as cost (ArrivalTimeObjective).

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/datastructures/NearestNeighbors.h>

#include <obspace/collision/spacetime.hpp>

namespace obspace::planning {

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
  /// Goal-tree neighbours considered when choosing a parent and tree nodes tried per connection.
  unsigned int neighbours = 8;
  /// Holonomic egos: every corner of every tree path and connection obeys this rule, so that each
  /// plan can be flown as planned with blended corners (none: corners are not checked; a view
  /// whose motions are not straight, e.g. Dubins, must leave it empty).
  std::optional<CornerRule> corners;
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
  /// Seeds the planner's own random generator (goal bias, sample times).
  void setSeed(std::uint32_t seed);
  /// The settings, also OMPL parameters ("range", "goal_bias", "neighbours" in params(), so an
  /// ompl::tools::Benchmark log records them); the setters throw InvalidInput out of range.
  const STRRTstarConfig& config() const { return config_; }
  void setRange(double range);
  double getRange() const { return config_.range; }
  void setGoalBias(double bias);
  double getGoalBias() const { return config_.goal_bias; }
  void setNeighbours(unsigned int k);
  unsigned int getNeighbours() const { return config_.neighbours; }

 private:
  struct Motion;
  using Tree = std::unique_ptr<ompl::NearestNeighbors<Motion*>>;
  // One iteration's pieces (each short, see strrtstar.cpp).
  void addGoalRoot();
  bool sampleInBound(ompl::base::State* state);
  Motion* extend(bool forward, const ompl::base::State* target);
  void tryConnect(Motion* fresh, bool forward);
  /// True if the motion from a start-tree node to a goal-tree node is valid and both its corners
  /// obey the corner rule.
  bool connects(const Motion* from_start, const Motion* to_goal) const;
  /// Tries the motion from a start-tree node straight to the goal at top speed; true if it
  /// improved the solution.
  bool directToGoal(Motion* from);
  void improve(Motion* from_start, Motion* to_goal);
  void prune();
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
  double horizon_ = 0.0;
  ompl::base::OptimizationObjectivePtr objective_;
};

}  // namespace obspace::planning
