// Every validity checker and motion validator called from four threads at once, as OMPL's
// parallel planners call them, answers exactly as it does serially (run under ThreadSanitizer by
// scripts/tsan.sh; docs/reliability.md).

#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <thread>
#include <vector>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include <obspace/collision/collision.hpp>
#include <obspace/collision/dubins.hpp>
#include <obspace/collision/spacetime.hpp>

#include "test_util.hpp"

namespace obspace::collision {
namespace {

namespace ob = ompl::base;
using test::square;

constexpr int kStates = 400;

// Seeded states spread over the space's bounds (our own generator: OMPL's samplers share a
// process-wide seed).
std::vector<ob::State*> states(const ob::SpaceInformationPtr& si, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<ob::State*> out;
  const ob::StateSpacePtr& space = si->getStateSpace();
  // x and y in [-10, 10]; the third coordinate is time in [0, 20] for the space-time space and a
  // heading in [-pi, pi) for SE2 and Dubins (compound spaces).
  const bool timed = !space->isCompound() && space->getDimension() == 3;
  for (int k = 0; k < kStates; ++k) {
    ob::State* s = si->allocState();
    std::vector<double> v;
    for (unsigned d = 0; d < space->getDimension(); ++d) {
      const double l = d < 2 ? -10.0 : (timed ? 0.0 : -3.14);
      const double h = d < 2 ? 10.0 : (timed ? 20.0 : 3.14);
      v.push_back(l + (h - l) * u(rng));
    }
    space->copyFromReals(s, v);
    out.push_back(s);
  }
  return out;
}

// Serial answers, then the same queries split over four threads (each thread all of them, in a
// different order): every answer must match, and the call counter must count every call.
void expectThreadSafe(const ob::SpaceInformationPtr& si, const ob::StateValidityChecker& checker,
                      const ob::MotionValidator& motion, const std::string& what) {
  const std::vector<ob::State*> s = states(si, 11);
  std::vector<char> valid(kStates), free(kStates);
  std::vector<double> clearance(kStates);
  for (int k = 0; k < kStates; ++k) {
    valid[k] = checker.isValid(s[k]);
    clearance[k] = checker.clearance(s[k]);
    free[k] = motion.checkMotion(s[k], s[(k + 1) % kStates]);
  }
  EXPECT_GT(std::count(valid.begin(), valid.end(), 1), 0) << what;
  EXPECT_GT(std::count(valid.begin(), valid.end(), 0), 0) << what;
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t) {
    pool.emplace_back([&, t] {
      for (int i = 0; i < kStates; ++i) {
        const int k = (i * (2 * t + 1) + 7 * t) % kStates;  // a different order per thread
        mismatches[t] += checker.isValid(s[k]) != static_cast<bool>(valid[k]);
        mismatches[t] += checker.clearance(s[k]) != clearance[k];
        mismatches[t] +=
            motion.checkMotion(s[k], s[(k + 1) % kStates]) != static_cast<bool>(free[k]);
      }
    });
  }
  for (std::thread& t : pool)
    t.join();
  for (int t = 0; t < 4; ++t)
    EXPECT_EQ(mismatches[t], 0) << what << ", thread " << t;
  for (ob::State* st : s)
    si->freeState(st);
}

std::vector<ConvexPolygon> obstacles() {
  return {square(-6, -6, 3), square(2, 1, 4), square(-2, 5, 2),
          ConvexPolygon({Point2(4, -8), Point2(8, -6), Point2(6, -2)})};
}

TEST(Concurrency, PlanarCheckersAnswerFourThreadsAsOne) {
  const auto field = std::make_shared<ObstacleField>(obstacles(), 0.5);
  const std::vector<std::pair<std::string, ob::StateSpacePtr>> spaces = {
      {"R2", std::make_shared<ob::RealVectorStateSpace>(2)},
      {"SE2", std::make_shared<ob::SE2StateSpace>()},
      {"Dubins", std::make_shared<DubinsSpace>(1.5)}};
  for (const auto& [name, space] : spaces) {
    ob::RealVectorBounds b(2);
    b.setLow(-10.0);
    b.setHigh(10.0);
    if (auto* rv = dynamic_cast<ob::RealVectorStateSpace*>(space.get()))
      rv->setBounds(b);
    else
      space->as<ob::SE2StateSpace>()->setBounds(b);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    auto checker = std::make_shared<FieldValidityChecker>(si, field);
    auto motion = std::make_shared<SweptMotionValidator>(si, field);
    si->setStateValidityChecker(checker);
    si->setMotionValidator(motion);
    si->setup();
    expectThreadSafe(si, *checker, *motion, name);
    EXPECT_EQ(checker->calls(), 5u * 2u * kStates) << name;  // isValid + clearance, 1 + 4 runs
    EXPECT_EQ(motion->calls(), 5u * kStates) << name;
    // OMPL's own motion counters, bumped from four threads, lose no count either.
    EXPECT_EQ(motion->getValidMotionCount() + motion->getInvalidMotionCount(), 5u * kStates)
        << name;
  }
}

TEST(Concurrency, SpaceTimeCheckersAnswerFourThreadsAsOne) {
  MovingObstacle moving;
  for (int k = 0; k <= 20; ++k) {
    moving.times.push_back(k);
    moving.spaces.emplace_back(square(-8.0 + 0.7 * k, -1.0, 2.0));
  }
  MovingObstacle still;
  still.times = {0.0};
  still.spaces = {ObstacleSpace(square(2, 4, 3))};
  const auto field =
      std::make_shared<SpaceTimeField>(std::vector<MovingObstacle>{moving, still}, 0.5, 1.0, 20.0);
  auto space = std::make_shared<SpaceTimeStateSpace>(-10, 10, -10, 10, 20.0, 5.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  auto checker = std::make_shared<SpaceTimeValidityChecker>(si, field);
  auto motion = std::make_shared<SpaceTimeMotionValidator>(si, field, 5.0);
  si->setStateValidityChecker(checker);
  si->setMotionValidator(motion);
  si->setup();
  expectThreadSafe(si, *checker, *motion, "space-time");
}

}  // namespace
}  // namespace obspace::collision
