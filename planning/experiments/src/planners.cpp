#include <obspace/collision/strrtstar.hpp>
#include <obspace/experiments/planners.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <functional>
#include <utility>

#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

namespace obspace::planning {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

template <typename Planner>
class Seeded final : public Planner, public Reseedable {
 public:
  explicit Seeded(const ob::SpaceInformationPtr& si) : Planner(si) {}
  void reseed(std::uint32_t seed) override { this->rng_.setLocalSeed(seed); }
};

template <typename Planner>
ob::PlannerPtr make(const ob::SpaceInformationPtr& si) {
  return std::make_shared<Seeded<Planner>>(si);
}

class SeededSTRRTstar final : public STRRTstar, public Reseedable {
 public:
  using STRRTstar::STRRTstar;
  void reseed(std::uint32_t seed) override { setSeed(seed); }
};

ob::PlannerPtr makeST(const ob::SpaceInformationPtr& si,
                      const std::optional<SpaceTimeContext>& st) {
  if (!st)
    throw InvalidInput(
        "STRRTstar plans in space-time: the scene has no moving obstacle (use "
        "RRTConnect or RRTstar)");
  return std::make_shared<SeededSTRRTstar>(si, st->view, st->speeds);
}

template <typename Planner>
ob::PlannerPtr makeGeometric(const ob::SpaceInformationPtr& si,
                             const std::optional<SpaceTimeContext>&) {
  return make<Planner>(si);
}

using Factory = ob::PlannerPtr (*)(const ob::SpaceInformationPtr&,
                                   const std::optional<SpaceTimeContext>&);
// The one list of planners (sorted by name).
const std::pair<const char*, Factory> kPlanners[] = {
    {"RRT", &makeGeometric<og::RRT>},
    {"RRTConnect", &makeGeometric<og::RRTConnect>},
    {"RRTstar", &makeGeometric<og::RRTstar>},
    {"STRRTstar", &makeST},
};

}  // namespace

std::vector<std::string> plannerNames() {
  std::vector<std::string> out;
  for (const auto& [name, factory] : kPlanners)
    out.emplace_back(name);
  return out;
}

std::string unknownPlannerMessage(const std::string& name) {
  std::string known;
  for (const auto& [n, factory] : kPlanners) {
    if (name == n)
      return "";
    known += (known.empty() ? "" : ", ") + std::string(n);
  }
  return "unknown planner '" + name + "' (known: " + known + ")";
}

ob::PlannerPtr makePlanner(const std::string& name, const ob::SpaceInformationPtr& si,
                           const std::optional<SpaceTimeContext>& space_time) {
  for (const auto& [n, factory] : kPlanners) {
    if (name == n)
      return factory(si, space_time);
  }
  throw InvalidInput(unknownPlannerMessage(name));
}

}  // namespace obspace::planning
