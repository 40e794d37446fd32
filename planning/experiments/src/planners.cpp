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

using Factory = ob::PlannerPtr (*)(const ob::SpaceInformationPtr&);
// The one list of planners (sorted by name).
const std::pair<const char*, Factory> kPlanners[] = {
    {"RRT", &make<og::RRT>},
    {"RRTConnect", &make<og::RRTConnect>},
    {"RRTstar", &make<og::RRTstar>},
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

ob::PlannerPtr makePlanner(const std::string& name, const ob::SpaceInformationPtr& si) {
  for (const auto& [n, factory] : kPlanners) {
    if (name == n)
      return factory(si);
  }
  throw InvalidInput(unknownPlannerMessage(name));
}

}  // namespace obspace::planning
