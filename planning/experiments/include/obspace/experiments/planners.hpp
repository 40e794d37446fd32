#pragma once
/// \file
/// The OMPL planners a scene may name: one table (planners.cpp) serves scene validation, the
/// runner and the error messages.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ompl::base {
class Planner;
class SpaceInformation;
}  // namespace ompl::base

namespace obspace::planning {

/// The planner names a scene may give, sorted: RRT, RRTConnect, RRTstar.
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

/// A new planner of that name (also a Reseedable); throws InvalidInput for an unknown name.
std::shared_ptr<ompl::base::Planner> makePlanner(
    const std::string& name, const std::shared_ptr<ompl::base::SpaceInformation>& si);

}  // namespace obspace::planning
