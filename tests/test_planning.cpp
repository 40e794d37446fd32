#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <obspace/collision/collision.hpp>
#include <obspace/experiments/planners.hpp>

#include "ompl_budget.hpp"
#include "test_util.hpp"

namespace obspace::experiments {
namespace {

using test::square;

TEST(Planning, PrismIsAClosedConvexShape) {
  const auto prism = makePrism(square(0, 0, 2));
  prism->computeLocalAABB();
  EXPECT_NEAR(prism->computeVolume(), 2.0 * 2.0 * 2.0, 1e-9);  // CCW faces: positive volume
}

// Validity and clearance against analytic distances to a 2 m square at the origin.
TEST(Planning, ClearanceMatchesAnalyticDistance) {
  const auto field =
      std::make_shared<ObstacleField>(std::vector<ConvexPolygon>{square(0, 0, 2)}, 0.5);
  struct Case {
    Point2 p;
    double distance;  // to the square
  };
  for (const Case& c :
       {Case{Point2(4, 1), 2.0}, Case{Point2(5, 6), 5.0}, Case{Point2(1, -0.7), 0.7},
        Case{Point2(2.9, 2.4), std::hypot(0.9, 0.4)}, Case{Point2(-1.5, 3.5), std::hypot(1.5, 1.5)},
        Case{Point2(-0.3, 1), 0.3}, Case{Point2(1, 1), 0.0}}) {
    EXPECT_NEAR(field->clearance(c.p), c.distance - 0.5, 1e-5) << c.p.transpose();
    // FCL's collision test agrees: free exactly when the distance exceeds the radius.
    if (std::abs(c.distance - 0.5) > 1e-3) {
      EXPECT_EQ(field->isFree(c.p), c.distance > 0.5) << c.p.transpose();
    }
  }
}

// The broad-phase manager answers as the analytic clearance does, over many obstacles.
TEST(Planning, BroadPhaseAgreesWithAnalyticClearance) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0), side(0.5, 4.0);
  std::vector<ConvexPolygon> obstacles;
  for (int k = 0; k < 60; ++k)
    obstacles.push_back(square(u(rng), u(rng), side(rng)));
  const ObstacleField field(obstacles, 0.8);
  int free = 0, checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const Point2 p(u(rng), u(rng));
    const double c = field.clearance(p);
    if (std::abs(c) < 1e-4)
      continue;  // too close to the boundary to call
    ++checked;
    free += c > 0;
    EXPECT_EQ(field.isFree(p), c > 0) << p.transpose() << " clearance " << c;
  }
  EXPECT_GT(checked, 1900);
  EXPECT_GT(free, 1000);
  EXPECT_LT(free, checked);
}

// A segment whose ends are free but which crosses a thin wall is caught by the swept check.
TEST(Planning, SweptSegmentCatchesThinWalls) {
  const ConvexPolygon wall({Point2(4.95, -5), Point2(5.05, -5), Point2(5.05, 5), Point2(4.95, 5)});
  const ObstacleField field(std::vector<ConvexPolygon>{wall}, 0.2);
  EXPECT_TRUE(field.isFree(Point2(3, 0)));
  EXPECT_TRUE(field.isFree(Point2(7, 0)));
  EXPECT_FALSE(field.isSegmentFree(Point2(3, 0), Point2(7, 0)));
  EXPECT_TRUE(field.isSegmentFree(Point2(3, 6), Point2(7, 6)));
  EXPECT_FALSE(field.isSegmentFree(Point2(3, 5.1), Point2(7, 5.1)));  // within the radius
}

// OMPL plans around an obstacle with the checker and the swept motion validator; every segment of
// the solution is free.
TEST(Planning, OmplPlansAroundObstacles) {
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
  ompl::base::RealVectorBounds bounds(2);
  bounds.setLow(-10);
  bounds.setHigh(10);
  space->setBounds(bounds);
  ompl::geometric::SimpleSetup ss(space);
  const auto field = std::make_shared<ObstacleField>(
      std::vector<ConvexPolygon>{square(-2, -8, 4), square(-2, -2, 4), square(-2, 4, 4)}, 0.3);
  const auto si = ss.getSpaceInformation();
  ss.setStateValidityChecker(std::make_shared<FieldValidityChecker>(si, field));
  si->setMotionValidator(std::make_shared<SweptMotionValidator>(si, field));
  ompl::base::ScopedState<> start(space), goal(space);
  start[0] = -8;
  start[1] = 0;
  goal[0] = 8;
  goal[1] = 0;
  ss.setStartAndGoalStates(start, goal);
  ss.setPlanner(std::make_shared<ompl::geometric::RRTConnect>(si));
  ompl::RNG::setSeed(7);
  ASSERT_TRUE(ss.solve(test::evaluations(200000)));  // a budget of checks, not of seconds
  const auto& path = ss.getSolutionPath();
  ASSERT_GE(path.getStateCount(), 3u);  // it must go around
  for (std::size_t k = 0; k + 1 < path.getStateCount(); ++k) {
    const auto* a = path.getState(k)->as<ompl::base::RealVectorStateSpace::StateType>();
    const auto* b = path.getState(k + 1)->as<ompl::base::RealVectorStateSpace::StateType>();
    EXPECT_TRUE(field->isSegmentFree(Point2(a->values[0], a->values[1]),
                                     Point2(b->values[0], b->values[1])));
  }
}

}  // namespace
}  // namespace obspace::experiments

namespace obspace::experiments {
namespace {

// checkMotion's last valid state: a straight motion that enters a square at a known fraction.
// The planar ego is an exact disc, so along +x it first touches the square x >= 4 when its
// centre is at 4 - r.
TEST(Planning, MotionValidatorFindsTheLastValidFraction) {
  const double r = 0.5;
  auto field = std::make_shared<ObstacleField>(std::vector<ConvexPolygon>{square(4, -1, 2)}, r);
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
  space->setBounds(-20.0, 20.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  auto checker = std::make_shared<FieldValidityChecker>(si, field);
  si->setStateValidityChecker(checker);
  auto motion = std::make_shared<SweptMotionValidator>(si, field);
  si->setMotionValidator(motion);
  si->setup();
  ompl::base::ScopedState<> a(space), b(space), last_state(space);
  a[0] = 0, a[1] = 0, b[0] = 10, b[1] = 0;
  std::pair<ompl::base::State*, double> last(last_state.get(), -1.0);
  EXPECT_FALSE(motion->checkMotion(a.get(), b.get(), last));
  const double expected = (4.0 - r) / 10.0;
  EXPECT_GT(last.second, 0.0);
  EXPECT_LT(last.second, 1.0);
  EXPECT_NEAR(last.second, expected, 1e-6);
  EXPECT_NEAR(last_state[0], 10.0 * last.second, 1e-9);
  // The prefix up to it is free, a little more is not.
  EXPECT_TRUE(field->isSegmentFree(Point2(0, 0), Point2(10.0 * last.second, 0)));
  EXPECT_FALSE(field->isSegmentFree(Point2(0, 0), Point2(10.0 * last.second + 1e-4, 0)));
  EXPECT_EQ(motion->calls(), 1u);  // the bisection does not count as checkMotion calls
  motion->resetCalls();
  EXPECT_EQ(motion->calls(), 0u);
}

}  // namespace
}  // namespace obspace::experiments

#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>

namespace obspace::experiments {
namespace {

namespace ob = ompl::base;

// The checkers read the plane position of any supported space, and refuse the others at
// construction rather than casting a state to the wrong type.
TEST(Planning, CheckersProjectSe2DubinsAndCompoundStates) {
  const auto field = std::make_shared<const ObstacleField>(
      std::vector<ConvexPolygon>{test::square(-1, -1, 2)}, 0.25);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(-10);
  bounds.setHigh(10);
  auto se2 = std::make_shared<ob::SE2StateSpace>();
  se2->setBounds(bounds);
  auto dubins = std::make_shared<ob::DubinsStateSpace>(1.0);
  dubins->setBounds(bounds);
  auto time = std::make_shared<ob::RealVectorStateSpace>(1);
  time->setBounds(0.0, 10.0);
  auto compound = std::make_shared<ob::CompoundStateSpace>();
  compound->addSubspace(se2, 1.0);
  compound->addSubspace(time, 1.0);
  for (const ob::StateSpacePtr& space : std::vector<ob::StateSpacePtr>{se2, dubins, compound}) {
    auto si = std::make_shared<ob::SpaceInformation>(space);
    const FieldValidityChecker checker(si, field);
    ob::ScopedState<> s(space);
    s.random();
    auto* plane = space == compound ? s->as<ob::CompoundState>()->components[0] : s.get();
    plane->as<ob::SE2StateSpace::StateType>()->setXY(0.0, 0.0);
    EXPECT_FALSE(checker.isValid(s.get())) << space->getName();
    plane->as<ob::SE2StateSpace::StateType>()->setXY(5.0, 0.0);
    EXPECT_TRUE(checker.isValid(s.get())) << space->getName();
    EXPECT_NEAR(checker.clearance(s.get()), 4.0 - 0.25, 1e-6);
  }
  // Straight for SE2 and the compound (one chord), curved for Dubins (pieces along the arcs).
  EXPECT_TRUE(PlaneView(*se2).straight());
  EXPECT_TRUE(PlaneView(*compound).straight());
  EXPECT_FALSE(PlaneView(*dubins).straight());
  EXPECT_NO_THROW(SweptMotionValidator(std::make_shared<ob::SpaceInformation>(dubins), field));
  // A space with no plane: refused, unless the caller says how to project it.
  auto so2 = std::make_shared<ob::SO2StateSpace>();
  auto so2_si = std::make_shared<ob::SpaceInformation>(so2);
  EXPECT_THROW(FieldValidityChecker(so2_si, field), InvalidInput);
  EXPECT_THROW(SweptMotionValidator(so2_si, field), InvalidInput);
  const FieldValidityChecker custom(so2_si, field, [](const ob::State* s) {
    const double a = s->as<ob::SO2StateSpace::StateType>()->value;
    return Point2(5.0 * std::cos(a), 5.0 * std::sin(a));  // a point on a circle of radius 5
  });
  ob::ScopedState<> angle(so2);
  angle->as<ob::SO2StateSpace::StateType>()->value = 0.3;
  EXPECT_TRUE(custom.isValid(angle.get()));
}

}  // namespace
}  // namespace obspace::experiments

namespace obspace::experiments {
namespace {

double segmentPointDistance(const Point2& a, const Point2& b, const Point2& p) {
  const Point2 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

bool segmentsCross(const Point2& a, const Point2& b, const Point2& u, const Point2& v) {
  auto cross = [](const Point2& o, const Point2& p, const Point2& q) {
    return (p - o).x() * (q - o).y() - (p - o).y() * (q - o).x();
  };
  return cross(a, b, u) * cross(a, b, v) < 0.0 && cross(u, v, a) * cross(u, v, b) < 0.0;
}

// The distance from segment ab to a convex polygon, computed without the field: 0 when an end
// lies inside or the segment crosses an edge, else the nearest of ends to edges and vertices to
// the segment.
double segmentPolygonDistance(const Point2& a, const Point2& b, const ConvexPolygon& poly) {
  if (poly.contains(a) || poly.contains(b))
    return 0.0;
  const std::vector<Point2>& v = poly.vertices();
  double best = std::min(poly.distance(a), poly.distance(b));
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Point2 &u = v[k], &w = v[(k + 1) % v.size()];
    if (segmentsCross(a, b, u, w))
      return 0.0;
    best = std::min(best, segmentPointDistance(a, b, u));
  }
  return best;
}

// Random fields of n parts (triangles to hexagons, 5-50 m across) in a square world sized to keep
// the density of 20 parts per km^2, queried by short and long segments and points: the grid's
// answers are those of a scan over every part, clear of the tolerance band at the radius.
TEST(ObstacleField, GridAnswersAsAScanOverEveryPart) {
  std::mt19937_64 rng(11);
  for (int n : {1, 20, 2000, 20000}) {
    const double side = 1000.0 * std::sqrt(n / 20.0);
    std::uniform_real_distribution<double> pos(0.0, side), size(5.0, 50.0), ang(0.0, 6.283);
    std::vector<ConvexPolygon> parts;
    for (int k = 0; k < n; ++k) {
      const Point2 c(pos(rng), pos(rng));
      const int sides = 3 + k % 4;
      const double r = size(rng) / 2.0, a0 = ang(rng);
      std::vector<Point2> v;
      for (int s = 0; s < sides; ++s) {
        const double a = a0 + 2.0 * std::numbers::pi * s / sides;
        v.emplace_back(c + r * Point2(std::cos(a), std::sin(a)));
      }
      parts.emplace_back(v);
    }
    const double radius = 15.0;
    const ObstacleField field(parts, radius);
    // Issue 24's memory target: at most 2 KiB a planar part, polygons included.
    EXPECT_LE(field.memoryBytes(), 2048u * static_cast<std::size_t>(n)) << n;
    EXPECT_GE(field.memoryBytes(), 64u * static_cast<std::size_t>(n)) << n;  // it holds them
    const int queries = n >= 20000 ? 300 : 1000;
    int blocked = 0, checked = 0;
    for (int q = 0; q < queries; ++q) {
      const Point2 a(pos(rng), pos(rng));
      const double reach = q % 10 == 0 ? side : (q % 3 == 0 ? 0.0 : 300.0);
      const Point2 b = a + reach * Point2(std::cos(ang(rng)), std::sin(ang(rng)));
      double nearest = std::numeric_limits<double>::infinity();
      for (const ConvexPolygon& p : parts)
        nearest = std::min(nearest, segmentPolygonDistance(a, b, p));
      if (std::abs(nearest - radius) < 1e-6)
        continue;  // within rounding of the radius: either answer is right
      ++checked;
      const bool free = nearest > radius;
      blocked += !free;
      ASSERT_EQ(field.isSegmentFree(a, b), free) << n << " parts, query " << q;
      if (reach == 0.0) {
        ASSERT_EQ(field.isFree(a), free) << n << " parts, query " << q;
      }
    }
    if (n >= 20) {  // both answers occur, so the comparison can fail
      EXPECT_GT(blocked, 0) << n;
    }
    EXPECT_LT(blocked, checked) << n;
  }
}

}  // namespace
}  // namespace obspace::experiments

#include <stdexcept>

namespace obspace::experiments {
namespace {

// A 2-D problem whose goal sits inside a box the ego cannot enter, so no run ever succeeds and a
// planner runs until its condition ends it; the checker's projection throws `fault` on its
// `at`-th call (never when at is 0).
struct FaultyProblem {
  explicit FaultyProblem(std::function<void()> fault, std::uint64_t at) {
    auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
    ompl::base::RealVectorBounds bounds(2);
    bounds.setLow(-10);
    bounds.setHigh(10);
    space->setBounds(bounds);
    si = std::make_shared<ompl::base::SpaceInformation>(space);
    const auto field = std::make_shared<ObstacleField>(
        std::vector<ConvexPolygon>{square(5, -1, 2), square(7, 1, 2), square(5, 3, 2),
                                   square(3, 1, 2)},
        0.3);
    checker = std::make_shared<FieldValidityChecker>(
        si, field, [this, fault, at](const ompl::base::State* s) {
          if (++calls == at)
            fault();
          const auto* v = s->as<ompl::base::RealVectorStateSpace::StateType>();
          return Point2(v->values[0], v->values[1]);
        });
    si->setStateValidityChecker(checker);
    si->setMotionValidator(std::make_shared<SweptMotionValidator>(si, field));
    si->setup();
    pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
    ompl::base::ScopedState<> start(space), goal(space);
    start[0] = -8;
    start[1] = 0;
    goal[0] = 6;  // inside the ring of boxes: unreachable
    goal[1] = 2;
    pdef->setStartAndGoalStates(start, goal);
  }
  ompl::base::SpaceInformationPtr si;
  std::shared_ptr<FieldValidityChecker> checker;
  ompl::base::ProblemDefinitionPtr pdef;
  std::uint64_t calls = 0;
};

// An exception other than InvalidInput inside a callback (here std::runtime_error, as a bug or an
// exhausted allocator would raise) is recorded, ends the planner through faultCondition() long
// before its budget, and comes back out of rethrowQueryFault(); the record is then cleared.
TEST(QueryFault, AnExceptionInACheckStopsThePlannerAndIsRethrownAfterSolve) {
  FaultyProblem p([] { throw std::runtime_error("injected fault"); }, 300);
  ompl::geometric::RRTConnect planner(p.si);
  planner.setProblemDefinition(p.pdef);
  std::uint64_t evaluations = 0;
  const ompl::base::PlannerTerminationCondition budget([&] { return ++evaluations > 200000; });
  planner.solve(ompl::base::plannerOrTerminationCondition(budget, faultCondition(p.si)));
  EXPECT_LT(evaluations, 2000u) << "the fault did not end the run";
  EXPECT_TRUE(p.checker->fault().raised());
  try {
    rethrowQueryFault(*p.si);
    FAIL() << "no fault rethrown";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "injected fault");
  }
  EXPECT_FALSE(p.checker->fault().raised());
  EXPECT_NO_THROW(rethrowQueryFault(*p.si));
}

// InvalidInput is the field's refusal of a state it cannot answer for: "not valid", no fault.
TEST(QueryFault, InvalidInputInACheckIsNotValidAndNoFault) {
  FaultyProblem p([] { throw InvalidInput("a state the field cannot answer for"); }, 5);
  ompl::base::ScopedState<> s(p.si->getStateSpace());
  s[0] = -8;
  s[1] = 0;
  for (int k = 0; k < 4; ++k)
    EXPECT_TRUE(p.checker->isValid(s.get()));
  EXPECT_FALSE(p.checker->isValid(s.get()));  // the 5th call throws InvalidInput
  EXPECT_TRUE(p.checker->isValid(s.get()));
  EXPECT_FALSE(p.checker->fault().raised());
  EXPECT_EQ(takeQueryFault(*p.si), nullptr);
}

// The scene runner's planners (makePlanner) or the fault condition in themselves: a bad_alloc in
// a check ends the run under an iteration budget it would otherwise use up, and is rethrown.
TEST(QueryFault, TheRunnersPlannersStopOnAFault) {
  FaultyProblem p([] { throw std::bad_alloc(); }, 400);
  const ompl::base::PlannerPtr planner = makePlanner("RRTConnect", p.si, std::nullopt);
  dynamic_cast<IterationBudgeted&>(*planner).setIterationLimit(100000);
  planner->setProblemDefinition(p.pdef);
  planner->solve(ompl::base::PlannerTerminationCondition([] { return false; }));
  EXPECT_LT(dynamic_cast<IterationBudgeted&>(*planner).iterations(), 5000u);
  EXPECT_THROW(rethrowQueryFault(*p.si), std::bad_alloc);
  // without a fault the same planner uses its whole budget
  FaultyProblem clean([] {}, 0);
  const ompl::base::PlannerPtr again = makePlanner("RRTConnect", clean.si, std::nullopt);
  dynamic_cast<IterationBudgeted&>(*again).setIterationLimit(3000);
  again->setProblemDefinition(clean.pdef);
  again->solve(ompl::base::PlannerTerminationCondition([] { return false; }));
  EXPECT_EQ(dynamic_cast<IterationBudgeted&>(*again).iterations(), 3000u);
  EXPECT_EQ(takeQueryFault(*clean.si), nullptr);
}

}  // namespace
}  // namespace obspace::experiments
