#include <obspace/collision/strrtstar.hpp>
#include <obspace/experiments/planners.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <functional>
#include <type_traits>
#include <utility>

#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

namespace obspace::experiments {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// A planner with a reseedable generator and an iteration count: solve() runs the planner under
// the given condition or-ed with one that counts its evaluations and ends the run after the limit,
// and with faultCondition(): a checker's or validator's fault (an exception other than
// InvalidInput in a callback) ends the run at once; the caller rethrows it (rethrowQueryFault).
template <typename Planner>
class Budgeted final : public Planner, public Reseedable, public IterationBudgeted {
 public:
  using Planner::Planner;
  using Planner::solve;
  void reseed(std::uint32_t seed) override {
    if constexpr (std::is_base_of_v<STRRTstar, Planner>)
      this->setSeed(seed);
    else
      this->rng_.setLocalSeed(seed);
  }
  void setIterationLimit(std::uint64_t n) override { limit_ = n; }
  std::uint64_t iterations() const override { return used_; }
  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    used_ = 0;
    const ob::PlannerTerminationCondition counted([this] {
      if (limit_ > 0 && used_ >= limit_)
        return true;
      ++used_;
      return false;
    });
    return Planner::solve(ob::plannerOrTerminationCondition(
        ob::plannerOrTerminationCondition(ptc, counted), faultCondition(this->si_)));
  }

 private:
  std::uint64_t limit_ = 0;
  std::uint64_t used_ = 0;
};

template <typename Planner>
ob::PlannerPtr make(const ob::SpaceInformationPtr& si) {
  return std::make_shared<Budgeted<Planner>>(si);
}

ob::PlannerPtr makeST(const ob::SpaceInformationPtr& si,
                      const std::optional<SpaceTimeContext>& st) {
  if (!st)
    throw InvalidInput(
        "STRRTstar plans in space-time: the scene has no moving obstacle (use "
        "RRTConnect or RRTstar)");
  STRRTstarConfig config;
  config.corners = st->corners;
  config.approach = st->approach;
  return std::make_shared<Budgeted<STRRTstar>>(si, st->view, st->speeds, config);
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

}  // namespace obspace::experiments
