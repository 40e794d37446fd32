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

namespace ompl::base {
class Planner;
}  // namespace ompl::base

namespace obspace::planning {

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

/// What a space-time planner needs to know beyond the space information: how states lie in
/// space and time, and the ego's speed bounds. Absent for planar problems.
struct SpaceTimeContext {
  SpaceTimeView view;
  SpeedBounds speeds;
};

/// A new planner of that name (also a Reseedable); throws InvalidInput for an unknown name, or
/// for STRRTstar without a space-time context.
std::shared_ptr<ompl::base::Planner> makePlanner(
    const std::string& name, const std::shared_ptr<ompl::base::SpaceInformation>& si,
    const std::optional<SpaceTimeContext>& space_time = std::nullopt);

}  // namespace obspace::planning
