// The fixed-wing ego and the collision layer for curved and space-time motions: sound Dubins
// motion checks (planar and in space-time), the STRRTstar planner's convergence on a corridor
// with an analytic optimum, and L1 guidance following a Dubins plan.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <random>

#include <ompl/base/PlannerData.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/base/spaces/TimeStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRT.h>

#include <obspace/collision/collision.hpp>
#include <obspace/collision/dubins.hpp>
#include <obspace/collision/spacetime.hpp>
#include <obspace/collision/strrtstar.hpp>
#include <obspace/experiments/flight.hpp>
#include <obspace/experiments/runner.hpp>

#include "test_util.hpp"

namespace obspace::experiments {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// n random convex polygons (rotated rectangles) in [-50, 50]^2.
std::vector<ConvexPolygon> randomParts(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(-45.0, 45.0), side(3.0, 12.0),
      angle(0.0, std::numbers::pi);
  std::vector<ConvexPolygon> out;
  for (int k = 0; k < n; ++k) {
    const double a = angle(rng), w = side(rng), h = side(rng);
    const Point2 c(u(rng), u(rng)), e1(w * std::cos(a), w * std::sin(a)),
        e2(-h * std::sin(a), h * std::cos(a));
    out.push_back(ConvexPolygon::parallelogram(c - 0.5 * (e1 + e2), e1, e2));
  }
  return out;
}

// A square Dubins world [-half, half]^2 with the turning radius rho; with a field, its checker
// and swept motion validator are installed. Set up.
struct DubinsWorld {
  std::shared_ptr<DubinsSpace> space;
  std::shared_ptr<ob::SpaceInformation> si;
  std::shared_ptr<SweptMotionValidator> validator;
};
DubinsWorld dubinsWorld(double rho, double half,
                        std::shared_ptr<const ObstacleField> field = nullptr) {
  DubinsWorld w;
  w.space = std::make_shared<DubinsSpace>(rho);
  ob::RealVectorBounds b(2);
  b.setLow(-half), b.setHigh(half);
  w.space->setBounds(b);
  w.si = std::make_shared<ob::SpaceInformation>(w.space);
  if (field) {
    w.si->setStateValidityChecker(std::make_shared<FieldValidityChecker>(w.si, field));
    w.validator = std::make_shared<SweptMotionValidator>(w.si, field);
    w.si->setMotionValidator(w.validator);
  }
  w.si->setup();
  return w;
}

// DubinsSpace's own solver: its paths end on the goal state, are never shorter than the straight
// line, and have the length OMPL's DubinsStateSpace gives (on inputs where OMPL does not abort).
TEST(FixedWing, DubinsSpaceMatchesOmplAndEndsOnTheGoal) {
  auto ours = std::make_shared<DubinsSpace>(2.0);
  auto ompl_space = std::make_shared<ob::DubinsStateSpace>(2.0);
  ob::RealVectorBounds b(2);
  b.setLow(-50), b.setHigh(50);
  ours->setBounds(b);
  ompl_space->setBounds(b);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0), h(-std::numbers::pi, std::numbers::pi);
  ob::ScopedState<> s1(ours), s2(ours), mid(ours);
  for (int k = 0; k < 2000; ++k) {
    auto* a = s1->as<ob::SE2StateSpace::StateType>();
    auto* c = s2->as<ob::SE2StateSpace::StateType>();
    a->setXY(u(rng), u(rng)), a->setYaw(h(rng));
    c->setXY(k % 4 == 0 ? a->getX() : u(rng), k % 4 == 0 ? a->getY() + 1e-3 : u(rng));
    c->setYaw(k % 8 == 0 ? a->getYaw() : h(rng));
    const double length = ours->distance(s1.get(), s2.get());
    const double chord = std::hypot(c->getX() - a->getX(), c->getY() - a->getY());
    EXPECT_GE(length, chord - 1e-9);
    EXPECT_NEAR(length, ompl_space->distance(s1.get(), s2.get()), 1e-6 * std::max(1.0, length));
    ours->interpolate(s1.get(), s2.get(), 1.0 - 1e-9, mid.get());
    const auto* m = mid->as<ob::SE2StateSpace::StateType>();
    EXPECT_LT(std::hypot(m->getX() - c->getX(), m->getY() - c->getY()), 1e-6 * (1.0 + length));
    EXPECT_LT(std::abs(std::remainder(m->getYaw() - c->getYaw(), 2 * std::numbers::pi)), 1e-6);
  }
}

TEST(FixedWing, ChordDeviationBoundsAnArc) {
  // An arc of radius rho and angle theta strays rho (1 - cos(theta / 2)) from its chord; the
  // bound from its length and chord is never below that, and tight within 16% for small arcs.
  const double rho = 10.0;
  for (double theta : {0.01, 0.1, 0.5, 1.0, 2.0, 3.0}) {
    const double s = rho * theta, c = 2.0 * rho * std::sin(theta / 2.0);
    const double truth = rho * (1.0 - std::cos(theta / 2.0));
    EXPECT_GE(chordDeviation(s, c), truth * (1.0 - 1e-9)) << theta;
    if (theta <= 0.5) {
      EXPECT_LE(chordDeviation(s, c), 1.16 * truth) << theta;
    }
  }
  EXPECT_EQ(chordDeviation(5.0, 5.0), 0.0);  // straight
}

TEST(FixedWing, CutCurveBoundsEveryPiece) {
  const DubinsWorld w = dubinsWorld(5.0, 50.0);
  const auto& dubins = w.space;
  const auto& si = w.si;
  const PlaneView view(*dubins);
  ob::ScopedState<> s1(dubins), s2(dubins), mid(dubins);
  s1->as<ob::SE2StateSpace::StateType>()->setXY(0, 0);
  s1->as<ob::SE2StateSpace::StateType>()->setYaw(0);
  s2->as<ob::SE2StateSpace::StateType>()->setXY(0, 3);
  s2->as<ob::SE2StateSpace::StateType>()->setYaw(std::numbers::pi);  // a U-turn
  const CurvePieces c = cutCurve(*si, view, s1.get(), s2.get(), 0.2);
  ASSERT_GT(c.points.size(), 3u);
  // Dense points of each piece stay within its deviation of its chord.
  for (std::size_t k = 0; k + 1 < c.points.size(); ++k) {
    EXPECT_LE(c.deviations[k], 0.2 + 1e-12);
    for (int i = 0; i <= 50; ++i) {
      const double f = c.fractions[k] + (c.fractions[k + 1] - c.fractions[k]) * i / 50.0;
      dubins->interpolate(s1.get(), s2.get(), f, mid.get());
      const Point2 p = view.xy(mid.get()), a = c.points[k], d = c.points[k + 1] - a;
      const double g = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
      EXPECT_LE((a + g * d - p).norm(), c.deviations[k] + 1e-9);
    }
  }
}

// The soundness test: 10,000 random Dubins motions among random obstacle spaces. No
// motion the validator accepts may touch an obstacle or leave the world anywhere on its true
// curve (sampled every 5 cm); the free motions it refuses are the price of its conservatism.
TEST(FixedWing, DubinsMotionValidationIsSound) {
  std::mt19937_64 rng(11);
  auto field = std::make_shared<ObstacleField>(randomParts(rng, 12), /*radius=*/1.5);
  const DubinsWorld w = dubinsWorld(6.0, 50.0, field);
  const auto& dubins = w.space;
  const auto& si = w.si;
  const auto& validator = w.validator;
  const PlaneView view(*dubins);
  std::uniform_real_distribution<double> u(-48.0, 48.0), yaw(-std::numbers::pi, std::numbers::pi),
      step(3.0, 30.0);
  ob::ScopedState<> s1(dubins), s2(dubins), mid(dubins);
  int accepted = 0, unsound = 0, refused_free = 0, free_total = 0, checked = 0;
  while (checked < 10000) {
    auto* a = s1->as<ob::SE2StateSpace::StateType>();
    auto* c = s2->as<ob::SE2StateSpace::StateType>();
    a->setXY(u(rng), u(rng)), a->setYaw(yaw(rng));
    const double h = yaw(rng), d = step(rng);
    c->setXY(a->getX() + d * std::cos(h), a->getY() + d * std::sin(h)), c->setYaw(yaw(rng));
    if (!si->isValid(s1.get()) || !si->satisfiesBounds(s2.get()))
      continue;
    ++checked;
    const bool ok = validator->checkMotion(s1.get(), s2.get());
    const double length = view.length(s1.get(), s2.get());
    bool free = true;
    const int n = std::max(2, static_cast<int>(std::ceil(length / 0.05)));
    for (int i = 0; free && i <= n; ++i) {
      dubins->interpolate(s1.get(), s2.get(), static_cast<double>(i) / n, mid.get());
      free = field->isFree(view.xy(mid.get())) && si->satisfiesBounds(mid.get());
    }
    accepted += ok;
    unsound += ok && !free;
    free_total += free;
    refused_free += free && !ok;
  }
  std::cerr << "Dubins soundness: " << checked << " motions, " << accepted << " accepted, "
            << unsound << " accepted in collision, " << refused_free << " of " << free_total
            << " free motions refused\n";
  EXPECT_EQ(unsound, 0);
  EXPECT_GT(accepted, 2000);                 // the test exercises accepted motions near obstacles
  EXPECT_LT(refused_free, free_total / 20);  // conservatism stays small
}

// One moving square field for space-time tests: a 10 m square moving +x at 2 m/s.
std::shared_ptr<const SpaceTimeField> movingField(double radius, double horizon) {
  MovingObstacle o;
  for (double t = 0.0; t <= horizon + 1e-9; t += 5.0) {
    o.times.push_back(t);
    o.spaces.emplace_back(test::square(-20.0 + 2.0 * t, -5.0, 10.0));
  }
  return std::make_shared<SpaceTimeField>(std::vector<MovingObstacle>{o}, radius, 10.0, horizon);
}

TEST(FixedWing, DubinsSpaceTimeMotionValidationIsSound) {
  std::mt19937_64 rng(5);
  const double horizon = 40.0, radius = 1.5;
  auto space = std::make_shared<DubinsSpaceTime>(-50, 50, -50, 50, horizon, 6.0, 10.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const auto field = movingField(radius, horizon);
  si->setStateValidityChecker(std::make_shared<SpaceTimeValidityChecker>(si, field));
  const SpaceTimeView view(*space);
  auto validator =
      std::make_shared<SpaceTimeMotionValidator>(si, field, SpeedBounds{4.0, 10.0}, view);
  si->setMotionValidator(validator);
  si->setup();
  std::uniform_real_distribution<double> u(-45.0, 45.0), yaw(-std::numbers::pi, std::numbers::pi),
      step(3.0, 30.0), t0(0.0, 30.0);
  ob::ScopedState<> s1(space), s2(space), mid(space);
  int accepted = 0, unsound = 0, infeasible_accepted = 0, checked = 0;
  while (checked < 3000) {
    const Point2 p(u(rng), u(rng));
    const double h = yaw(rng), d = step(rng), ta = t0(rng);
    view.place(s1.get(), p, yaw(rng), ta);
    view.place(s2.get(), p + d * Point2(std::cos(h), std::sin(h)), yaw(rng), ta);
    const double length = view.plane().length(s1.get(), s2.get());
    std::uniform_real_distribution<double> speed(3.0, 11.0);
    view.setTime(s2.get(), ta + length / speed(rng));
    if (!si->isValid(s1.get()) || !si->satisfiesBounds(s2.get()))
      continue;
    ++checked;
    const bool ok = validator->checkMotion(s1.get(), s2.get());
    const double v = length / (view.time(s2.get()) - ta);
    infeasible_accepted += ok && (v < 4.0 - 1e-6 || v > 10.0 + 1e-6);
    bool free = true;
    const int n = std::max(2, static_cast<int>(std::ceil(length / 0.05)));
    for (int i = 0; free && i <= n; ++i) {
      space->interpolate(s1.get(), s2.get(), static_cast<double>(i) / n, mid.get());
      free = field->isFree(view.xy(mid.get()), view.time(mid.get()));
    }
    accepted += ok;
    unsound += ok && !free;
  }
  EXPECT_EQ(unsound, 0);
  EXPECT_EQ(infeasible_accepted, 0);
  EXPECT_GT(accepted, 500);
}

TEST(FixedWing, SpaceTimeViewRefusesUnknownSpaces) {
  auto so2 = std::make_shared<ob::SO2StateSpace>();
  EXPECT_THROW(SpaceTimeView{*so2}, InvalidInput);
  auto time = std::make_shared<ob::TimeStateSpace>();
  time->setBounds(0.0, 10.0);
  auto rv = std::make_shared<ob::RealVectorStateSpace>(2);
  rv->setBounds(-1, 1);
  auto compound = std::make_shared<ob::CompoundStateSpace>();
  compound->addSubspace(rv, 1.0);
  compound->addSubspace(time, 1.0);
  const SpaceTimeView view(*compound);  // RealVector(2) x TimeStateSpace: built in
  ob::ScopedState<> s(compound);
  view.place(s.get(), Point2(0.5, -0.25), 0.0, 3.0);
  EXPECT_EQ(view.xy(s.get()), Point2(0.5, -0.25));
  EXPECT_EQ(view.time(s.get()), 3.0);
}

// The corridor y in [-20, 20], x from 0 to 200, crossed by a block x in [95, 105] that covers
// the corridor until its trailing edge y = -18 + 10 (t - clear_at) passes (clear_at 12: y = -138
// + 10 t). The ego (radius 2, 10 m/s) can be at x = 95 no earlier than t = clear_at (at y = -20);
// the fastest arrival flies there, then straight to the goal (200, 0): clear_at + sqrt(105^2 +
// 20^2) / 10, less 0.05 s for the 0.5 m goal tolerance. The block is `height` tall.
struct Corridor {
  std::shared_ptr<og::SimpleSetup> ss;
  std::shared_ptr<SeedSequence> seeds = std::make_shared<SeedSequence>();
  double clear_at;
  // The fastest arrival [s] (see above).
  double optimum() const { return clear_at + 10.68878 - 0.05; }
  // The late variant: the block clears at t = 45, past STRRTstar's first time bound (39.9 s).
  static Corridor late() { return Corridor(45.0, 500.0, 90.0); }
  explicit Corridor(double clear_time = 12.0, double height = 200.0, double horizon = 60.0)
      : clear_at(clear_time) {
    const double speed = 10.0;
    MovingObstacle block;
    for (double t = 0.0; t <= horizon + 1e-9; t += 5.0) {
      const double trailing = -18.0 + 10.0 * (t - clear_at);
      block.times.push_back(t);
      block.spaces.emplace_back(
          ConvexPolygon({Point2(95, trailing), Point2(105, trailing),
                         Point2(105, trailing + height), Point2(95, trailing + height)}));
    }
    auto field =
        std::make_shared<SpaceTimeField>(std::vector<MovingObstacle>{block}, 2.0, speed, horizon);
    auto space = std::make_shared<SpaceTimeStateSpace>(0, 200, -20, 20, horizon, speed);
    const Point2 start(0, 0), goal(200, 0);
    const SpaceTimeExtent extent = space->extent();
    auto s = seeds;
    space->setStateSamplerAllocator([s, extent, start, goal](const ob::StateSpace* sp) {
      return std::make_shared<SpaceTimeSampler>(sp, extent, start, goal, s->next());
    });
    ss = std::make_shared<og::SimpleSetup>(space);
    auto si = ss->getSpaceInformation();
    si->setStateValidityChecker(std::make_shared<SpaceTimeValidityChecker>(si, field));
    si->setMotionValidator(std::make_shared<SpaceTimeMotionValidator>(si, field, speed));
    ob::ScopedState<> s0(space);
    s0[0] = 0, s0[1] = 0, s0[2] = 0;
    ss->addStartState(s0);
    ss->setGoal(std::make_shared<SpaceTimeGoal>(si, extent, start, goal, 0.5, seeds));
  }
  // Arrival time of the planner's solution after `iterations` evaluations of its termination
  // condition (an iteration budget: the same on any machine; infinity if none).
  double solve(const ob::PlannerPtr& planner, std::uint64_t iterations, std::uint64_t seed) {
    seeds->reset(seed);
    ss->clear();
    ss->setPlanner(planner);
    ss->setup();
    std::uint64_t used = 0;
    const ob::PlannerTerminationCondition budget(
        [&used, iterations] { return ++used > iterations; });
    if (!ss->solve(budget) || !ss->haveExactSolutionPath())
      return std::numeric_limits<double>::infinity();
    const og::PathGeometric& path = ss->getSolutionPath();
    return path.getState(path.getStateCount() - 1)
        ->as<ob::RealVectorStateSpace::StateType>()
        ->values[2];
  }
};

TEST(FixedWing, STRRTstarConvergesToTheAnalyticArrivalTime) {
  Corridor c;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    auto si = c.ss->getSpaceInformation();
    auto st = std::make_shared<STRRTstar>(si, SpaceTimeView(*si->getStateSpace()),
                                          SpeedBounds{0.0, 10.0});
    st->setSeed(static_cast<std::uint32_t>(seed));
    const double arrival = c.solve(st, 100000, seed);
    auto rrt = std::make_shared<og::RRT>(si);
    const double first = c.solve(rrt, 100000, seed);
    std::cerr << "corridor seed " << seed << ": STRRTstar " << arrival << " s, RRT " << first
              << " s, optimum " << c.optimum() << " s\n";
    EXPECT_GE(arrival, c.optimum() - 0.02);  // sound: never faster than possible
    EXPECT_LE(arrival, 1.05 * c.optimum());
    EXPECT_LE(arrival, first);
  }
}

// 50 seeded short runs (3,000 iterations each, a fresh planner per run, as Benchmark runs do) on
// the corridor and on its late variant (the block clears at t = 45, past the first time bound, so
// the bound grows in batches): every solution is a chain of valid motions forward in time, never
// faster than the optimum. Under scripts/sanitize.sh this is the CI share of STRRTstar's ASan +
// UBSan runs.
TEST(FixedWing, STRRTstarShortSeededRunsGiveValidPaths) {
  // 50 runs in CI; OBSPACE_STRRTSTAR_RUNS=1000 in the sanitizer build is the by-hand run of
  // docs/reliability.md.
  const char* given = std::getenv("OBSPACE_STRRTSTAR_RUNS");
  const int runs = given ? std::clamp(std::atoi(given), 1, 100000) : 50;
  Corridor early, late = Corridor::late();
  for (Corridor* c : {&early, &late}) {
    int solved = 0;
    for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(runs); ++seed) {
      auto si = c->ss->getSpaceInformation();
      auto st = std::make_shared<STRRTstar>(si, SpaceTimeView(*si->getStateSpace()),
                                            SpeedBounds{0.0, 10.0});
      st->setSeed(static_cast<std::uint32_t>(seed));
      const double arrival = c->solve(st, 3000, seed);
      if (!std::isfinite(arrival))
        continue;
      ++solved;
      EXPECT_GE(arrival, c->optimum() - 0.02) << "seed " << seed;
      const og::PathGeometric& path = c->ss->getSolutionPath();
      for (std::size_t k = 0; k + 1 < path.getStateCount(); ++k) {
        EXPECT_TRUE(si->checkMotion(path.getState(k), path.getState(k + 1)))
            << "seed " << seed << " motion " << k;
      }
    }
    std::cerr << (c == &early ? "corridor" : "late corridor") << ": " << solved << " of " << runs
              << " runs solved\n";
    EXPECT_GE(solved, runs * 4 / 5);
  }
}

// The planner's settings are OMPL parameters (a Benchmark log records them), range-checked.
TEST(FixedWing, STRRTstarSettingsAreOmplParameters) {
  Corridor c;
  auto si = c.ss->getSpaceInformation();
  STRRTstar st(si, SpaceTimeView(*si->getStateSpace()), SpeedBounds{0.0, 10.0});
  for (const char* name : {"range", "goal_bias", "neighbours", "time_bound_factor_initial",
                           "time_bound_factor_increase", "initial_batch_size", "rewire_goal_tree"})
    EXPECT_TRUE(st.params().hasParam(name)) << name;
  EXPECT_TRUE(st.params().setParam("goal_bias", "0.2"));
  EXPECT_DOUBLE_EQ(st.getGoalBias(), 0.2);
  EXPECT_TRUE(st.params().setParam("neighbours", "12"));
  EXPECT_EQ(st.config().neighbours, 12u);
  EXPECT_TRUE(st.params().setParam("time_bound_factor_initial", "3"));
  EXPECT_DOUBLE_EQ(st.config().time_bound_factor, 3.0);
  EXPECT_TRUE(st.params().setParam("time_bound_factor_increase", "1.5"));
  EXPECT_DOUBLE_EQ(st.config().time_bound_growth, 1.5);
  EXPECT_TRUE(st.params().setParam("initial_batch_size", "100"));
  EXPECT_EQ(st.config().batch_size, 100u);
  EXPECT_TRUE(st.params().setParam("rewire_goal_tree", "0"));
  EXPECT_FALSE(st.config().rewire_goal_tree);
  EXPECT_THROW(st.setGoalBias(1.0), InvalidInput);
  EXPECT_THROW(st.setNeighbours(0), InvalidInput);
  EXPECT_THROW(st.setRange(-1.0), InvalidInput);
  EXPECT_THROW(st.setTimeBoundFactor(1.0), InvalidInput);
  EXPECT_THROW(st.setTimeBoundGrowth(0.5), InvalidInput);
  EXPECT_THROW(st.setBatchSize(0), InvalidInput);
}

// The time bound grows in batches: the block clears the corridor only at t = 45, so the optimum
// (55.64 s) lies beyond the first batch's bound (2 x the earliest arrival's 19.95 s = 39.9 s).
// The first batch (512 iterations) cannot solve; the second (bound 79.8 s) can, and the planner
// then converges near the optimum.
TEST(FixedWing, STRRTstarGrowsItsTimeBoundInBatches) {
  Corridor c = Corridor::late();
  auto si = c.ss->getSpaceInformation();
  auto st =
      std::make_shared<STRRTstar>(si, SpaceTimeView(*si->getStateSpace()), SpeedBounds{0.0, 10.0});
  st->setSeed(1);
  EXPECT_FALSE(std::isfinite(c.solve(st, 100, 1)));
  EXPECT_EQ(st->batches(), 1u);
  EXPECT_NEAR(st->timeBound(), 2.0 * 19.95, 1e-9);
  EXPECT_FALSE(std::isfinite(c.solve(st, 513, 1)));  // ss->clear() starts a fresh run
  EXPECT_EQ(st->batches(), 2u);
  EXPECT_NEAR(st->timeBound(), 4.0 * 19.95, 1e-9);
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    st->setSeed(seed);
    const double arrival = c.solve(st, 60000, seed);
    std::cerr << "late corridor seed " << seed << ": " << arrival << " s in " << st->batches()
              << " batches, optimum " << c.optimum() << " s\n";
    EXPECT_GE(arrival, c.optimum() - 0.02);
    EXPECT_LE(arrival, 1.05 * c.optimum());
    EXPECT_GE(st->batches(), 2u);
  }
}

// Goal-tree rewiring moves nodes below earlier-arriving new ones; every goal-tree edge it leaves
// is still a valid motion forward in time, and with rewiring off nothing is moved.
TEST(FixedWing, STRRTstarRewiresItsGoalTreeSoundly) {
  Corridor c;
  auto si = c.ss->getSpaceInformation();
  for (bool rewire : {true, false}) {
    auto st = std::make_shared<STRRTstar>(si, SpaceTimeView(*si->getStateSpace()),
                                          SpeedBounds{0.0, 10.0});
    st->setRewireGoalTree(rewire);
    st->setSeed(4);
    const double arrival = c.solve(st, 20000, 4);
    EXPECT_GE(arrival, c.optimum() - 0.02);
    if (rewire)
      EXPECT_GT(st->rewires(), 0u);
    else
      EXPECT_EQ(st->rewires(), 0u);
    ob::PlannerData data(si);
    st->getPlannerData(data);
    std::size_t edges = 0;
    for (unsigned int v = 0; v < data.numVertices(); ++v) {
      std::vector<unsigned int> out;
      data.getEdges(v, out);
      for (unsigned int w : out) {
        ++edges;
        EXPECT_TRUE(si->checkMotion(data.getVertex(v).getState(), data.getVertex(w).getState()));
      }
    }
    EXPECT_GT(edges, 100u);
  }
}

// A fixed-wing flight of a Dubins plan (radius 1.25 x the turn radius, as scenes plan) stays
// within 10% of the separation of the plan, with speed changes between motions.
TEST(FixedWing, L1GuidanceFollowsADubinsPlan) {
  const double turn_radius = 150.0, speed = 40.0, separation = 40.0;
  const DubinsWorld w = dubinsWorld(1.25 * turn_radius, 3000.0);
  const auto& dubins = w.space;
  const PlaneView view(*dubins);
  // Three motions: a left turn, an S-bend and a right turn, flown at 40, 30 and 35 m/s.
  const double xs[] = {0, 800, 1200, 2000}, ys[] = {0, 400, -200, 300},
               yaws[] = {0, 0.5, -0.8, 1.2}, speeds[] = {40, 30, 35};
  std::vector<Waypoint> plan;
  ob::ScopedState<> a(dubins), c(dubins), mid(dubins);
  double t = 0.0;
  for (int k = 0; k < 3; ++k) {
    a->as<ob::SE2StateSpace::StateType>()->setXY(xs[k], ys[k]);
    a->as<ob::SE2StateSpace::StateType>()->setYaw(yaws[k]);
    c->as<ob::SE2StateSpace::StateType>()->setXY(xs[k + 1], ys[k + 1]);
    c->as<ob::SE2StateSpace::StateType>()->setYaw(yaws[k + 1]);
    const double length = view.length(a.get(), c.get());
    const int n = static_cast<int>(std::ceil(length / 2.0));
    for (int i = k == 0 ? 0 : 1; i <= n; ++i) {
      dubins->interpolate(a.get(), c.get(), static_cast<double>(i) / n, mid.get());
      plan.push_back({view.xy(mid.get()), t + length / speeds[k] * i / n});
    }
    t += length / speeds[k];
  }
  FlightConfig config;
  config.fixed_wing = true;
  config.min_speed = 25.0;
  config.max_speed = speed;
  config.max_turn_rate = speed / turn_radius;
  config.acceleration = 10.0;
  config.separation = separation;
  config.goal_tolerance = 25.0;
  config.lookahead = kLookaheadShare * 1.25 * turn_radius / speed;
  const FlightResult r = flyEpisode(plan, {}, config);
  std::cerr << "L1 flight: max tracking error " << r.max_tracking_error << " m\n";
  EXPECT_TRUE(r.reached);
  EXPECT_LE(r.max_tracking_error, 0.1 * separation);
  EXPECT_NEAR(r.length, planarLength(plan), 0.02 * planarLength(plan));
}

// A U-turn whose arc grazes a square that its chord stays far from: refused (a chord check
// would accept it), and the last valid state lies on the arc, before the contact.
TEST(FixedWing, LastValidStateFollowsTheArc) {
  // The arc is the half circle about (0, 1.5) of radius 1.5: it reaches x = 1.5 at y = 1.5.
  auto field = std::make_shared<ObstacleField>(
      std::vector<ConvexPolygon>{test::square(1.7, 1.0, 1.0)}, /*radius=*/0.3);
  const DubinsWorld w = dubinsWorld(1.5, 10.0, field);
  const auto& dubins = w.space;
  const auto& validator = w.validator;
  ob::ScopedState<> s1(dubins), s2(dubins), last_state(dubins);
  s1->as<ob::SE2StateSpace::StateType>()->setXY(0, 0);
  s1->as<ob::SE2StateSpace::StateType>()->setYaw(0);
  s2->as<ob::SE2StateSpace::StateType>()->setXY(0, 3);
  s2->as<ob::SE2StateSpace::StateType>()->setYaw(std::numbers::pi);
  EXPECT_TRUE(field->isSegmentFree(Point2(0, 0), Point2(0, 3)));  // the chord is clear
  std::pair<ob::State*, double> last(last_state.get(), -1.0);
  EXPECT_FALSE(validator->checkMotion(s1.get(), s2.get(), last));
  EXPECT_GT(last.second, 0.1);
  EXPECT_LT(last.second, 0.5);  // before the arc's widest point
  const auto* v = last_state->as<ob::SE2StateSpace::StateType>();
  const Point2 p(v->getX(), v->getY());
  EXPECT_NEAR((p - Point2(0, 1.5)).norm(), 1.5, 1e-6);  // on the arc, not on the chord
  EXPECT_GT(field->clearance(p), -1e-6);
  EXPECT_LT(field->clearance(p), 0.2);  // close to the contact
}

// A Dubins motion between two states inside the world whose U-turn loops out of it is refused.
TEST(FixedWing, CurvesStayInsideTheWorld) {
  const DubinsWorld w =
      dubinsWorld(3.0, 10.0, std::make_shared<ObstacleField>(std::vector<ConvexPolygon>{}, 0.3));
  const auto& dubins = w.space;
  const auto& si = w.si;
  const auto& validator = w.validator;
  ob::ScopedState<> s1(dubins), s2(dubins);
  s1->as<ob::SE2StateSpace::StateType>()->setXY(8, 0);
  s1->as<ob::SE2StateSpace::StateType>()->setYaw(0);
  s2->as<ob::SE2StateSpace::StateType>()->setXY(8, 1);
  s2->as<ob::SE2StateSpace::StateType>()->setYaw(-std::numbers::pi);  // turn back: to x = 11
  EXPECT_TRUE(si->isValid(s1.get()) && si->isValid(s2.get()));
  EXPECT_FALSE(validator->checkMotion(s1.get(), s2.get()));
  s1->as<ob::SE2StateSpace::StateType>()->setXY(-2, 0);  // the same U-turn well inside
  s2->as<ob::SE2StateSpace::StateType>()->setXY(-2, 1);
  EXPECT_TRUE(validator->checkMotion(s1.get(), s2.get()));
}

// Parabolic corner blends: the blended path starts and ends where the plan does, accelerates at
// most at the limit, and strays |dv|^2 / (8 a) from the corner; too little room gives none.
TEST(FixedWing, CornerBlendsAreFeasible) {
  const std::vector<Waypoint> plan{
      {Point2(0, 0), 0.0}, {Point2(100, 0), 10.0}, {Point2(100, 100), 20.0}};
  const double accel = 4.0, dt = 0.01;
  const auto blended = blendCorners(plan, accel, dt);
  ASSERT_TRUE(blended.has_value());
  EXPECT_EQ(blended->front().p, plan.front().p);
  EXPECT_EQ(blended->back().p, plan.back().p);
  double closest = 1e9;
  for (std::size_t k = 2; k < blended->size(); ++k) {
    const Waypoint &a = (*blended)[k - 2], &m = (*blended)[k - 1], &c = (*blended)[k];
    const Point2 acc = ((c.p - m.p) / (c.t - m.t) - (m.p - a.p) / (m.t - a.t)) / (c.t - m.t);
    EXPECT_LE(acc.norm(), accel * 1.01) << m.t;
    closest = std::min(closest, (m.p - Point2(100, 0)).norm());
  }
  const double dv = std::hypot(10.0, 10.0);  // (10, 0) m/s to (0, 10) m/s
  EXPECT_NEAR(closest, dv * dv / (8.0 * accel), 0.05);
  EXPECT_FALSE(blendCorners(plan, 0.5, dt).has_value());  // 28 s of blend in 10 s segments
}

}  // namespace
}  // namespace obspace::experiments
