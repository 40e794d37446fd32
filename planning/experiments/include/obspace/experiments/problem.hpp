#pragma once
/// \file
/// One OMPL problem for a scene, planar or space-time, for a holonomic ego (x, y) / (x, y, t) or
/// a fixed-wing one (Dubins: x, y, heading) / (x, y, heading, t), behind one small interface: the
/// runner plans every method's obstacle spaces on it by switching fields.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <obspace/collision/moving_obstacle.hpp>
#include <obspace/experiments/flight.hpp>
#include <obspace/experiments/planners.hpp>
#include <obspace/experiments/scene.hpp>

namespace ompl::geometric {
class SimpleSetup;
class PathGeometric;
}  // namespace ompl::geometric

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::collision {
class SeedSequence;
}  // namespace obspace::collision

namespace obspace::experiments {

/// A scene's OMPL setup with one collision field per method. Built by makePlanningProblem.
class PlanningProblem {
 public:
  virtual ~PlanningProblem() = default;
  /// The setup (state space, start, goal, validity checker, motion validator), set up.
  virtual ompl::geometric::SimpleSetup& setup() = 0;
  /// Number of fields (methods).
  virtual std::size_t fieldCount() const = 0;
  /// Points the validity checker and motion validator at field m (between runs only).
  virtual void useField(std::size_t m) = 0;
  /// Before a run: restarts the random draws from seed (samplers, goal sampling) and the call
  /// counts; returns the seed for the planner's own generator.
  virtual std::uint32_t beginRun(std::uint64_t seed) = 0;
  /// State validity checks and motion checks since the last beginRun().
  virtual std::uint64_t stateChecks() const = 0;
  virtual std::uint64_t motionChecks() const = 0;
  /// A solved path as timed world waypoints along the space's own interpolation (Dubins curves
  /// sampled every few metres; planar: flown at the ego's top speed from time 0).
  virtual std::vector<Waypoint> waypoints(const ompl::geometric::PathGeometric& path) const = 0;
  /// True for space-time problems.
  virtual bool spaceTime() const = 0;
  /// True if the timed waypoints, joined by straight (space-time) segments, are clear of the
  /// current field's obstacles with margin [m] to spare and within the speed bound (space-time).
  virtual bool pathFree(const std::vector<Waypoint>& path, double margin) const = 0;
  /// Why no run on the current field can succeed, or "": the start lies within the separation
  /// radius of an obstacle space at time 0, or the goal does (at every slice time, in
  /// space-time).
  virtual std::string blockedEndpoint() const = 0;
  /// The space-time view and speed bounds (space-time problems), for planners that need them.
  virtual std::optional<SpaceTimeContext> spaceTimeContext() const = 0;
};

/// The problem of the scene with fields[m] built from spaces[m] (per obstacle; a moving scene
/// plans in space-time, a static one in the plane with each obstacle's first space).
std::unique_ptr<PlanningProblem> makePlanningProblem(
    const Scene& scene, const std::vector<std::vector<MovingObstacle>>& spaces);

}  // namespace obspace::experiments
