#pragma once
// Planner budgets for tests that count work, not seconds: the same run on every machine and
// under the sanitizers (tests are bound by iterations or seeds, never by the wall clock).

#include <memory>

#include <ompl/base/PlannerTerminationCondition.h>

namespace obspace::test {

/// A termination condition that ends the solve at its n-th evaluation (the planners evaluate it
/// about once per iteration; with a seeded OMPL RNG the run is the same on every machine).
inline ompl::base::PlannerTerminationCondition evaluations(long n) {
  auto left = std::make_shared<long>(n);
  return ompl::base::PlannerTerminationCondition([left] { return --*left < 0; });
}

}  // namespace obspace::test
