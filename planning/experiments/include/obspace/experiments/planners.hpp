#pragma once
/// \file
/// The OMPL planners a scene may name: one table (planners.cpp) serves scene validation, the
/// runner and the error messages.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <obspace/collision/spacetime.hpp>
#include <obspace/collision/strrtstar.hpp>

namespace ompl::base {
class Planner;
}  // namespace ompl::base

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// The planner names a scene may give, sorted: RRT, RRTConnect, RRTstar, STRRTstar (the
/// project's own time-optimal space-time planner, strrtstar.hpp; space-time scenes only).
std::vector<std::string> plannerNames();

/// "" if name is a known planner, else "unknown planner 'NAME' (known: ...)".
std::string unknownPlannerMessage(const std::string& name);

/// A planner whose own random generator (goal bias, ...) is reseeded before each run, so a run does
/// not depend on which planners were built or run before it.
class Reseedable {
 public:
  virtual ~Reseedable() = default;
  virtual void reseed(std::uint32_t seed) = 0;
};

/// A planner that counts its iterations and can stop after a number of them, whatever the clock
/// says (docs/planning.md, "Planner budgets"). An iteration is one evaluation of the termination
/// condition that lets the planner go on: for STRRTstar one pass of its loop; for OMPL's RRT,
/// RRTConnect and RRTstar one pass of their main loop, plus one per goal-sampling attempt while
/// no goal state is known. The count restarts with every solve().
class IterationBudgeted {
 public:
  virtual ~IterationBudgeted() = default;
  /// Stop after n iterations (0: no iteration limit; the termination condition given decides).
  virtual void setIterationLimit(std::uint64_t n) = 0;
  /// Iterations the last solve() ran.
  virtual std::uint64_t iterations() const = 0;
};

/// What a space-time planner needs to know beyond the space information: how states lie in
/// space and time, the ego's speed bounds and, for a holonomic ego, the corner rule its plans
/// must obey to be flown as planned (STRRTstar obeys it; OMPL's planners do not know it). Absent
/// for planar problems.
struct SpaceTimeContext {
  SpaceTimeView view;
  SpeedBounds speeds;
  std::optional<CornerRule> corners;
  /// A holonomic replan's approach (Scene::approach at time 0): the start's corner obeys
  /// `corners` as well.
  std::optional<std::pair<Point2, double>> approach;
};

/// A new planner of that name (also a Reseedable and an IterationBudgeted); throws InvalidInput for
/// an unknown name, or for STRRTstar without a space-time context.
std::shared_ptr<ompl::base::Planner> makePlanner(
    const std::string& name, const std::shared_ptr<ompl::base::SpaceInformation>& si,
    const std::optional<SpaceTimeContext>& space_time = std::nullopt);

}  // namespace obspace::experiments
