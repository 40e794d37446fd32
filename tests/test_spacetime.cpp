// Space-time collision layer: hulls, tubes between slices, the forward-time motion validator and
// planning in (x, y, t) with OMPL.

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRT.h>

#include <obspace/collision/spacetime.hpp>
#include <obspace/experiments/flight.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "ompl_budget.hpp"
#include "test_util.hpp"

namespace obspace::experiments {
namespace {

using test::square;

TEST(SpaceTime, HullOfACubeHasSixFacesAndUnitVolume) {
  std::vector<fcl::Vector3d> pts;
  for (int i = 0; i < 8; ++i)
    pts.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  pts.emplace_back(0.5, 0.5, 0.5);  // interior point: dropped
  pts.emplace_back(0.5, 0.0, 0.0);  // on an edge: dropped
  const auto hull = convexHull3d(pts);
  EXPECT_EQ(hull->getFaceCount(), 6);
  EXPECT_EQ(hull->getVertices().size(), 8u);
  EXPECT_NEAR(hull->computeVolume(), 1.0, 1e-12);  // positive: faces wound outward
}

TEST(SpaceTime, HullRefusesFlatPoints) {
  std::vector<fcl::Vector3d> pts{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_THROW(convexHull3d(pts), InvalidInput);
}

// The hull of two parallel polygons: its volume is the prismatoid formula h/6 (A0 + 4 Am + A1),
// Am the area of the middle cross-section (the Minkowski average).
TEST(SpaceTime, SliceHullVolumeIsThePrismatoidFormula) {
  const ConvexPolygon a = square(0, 0, 2);
  const ConvexPolygon b = ConvexPolygon({Point2(5, 1), Point2(7, 0), Point2(8, 3)});
  const auto hull = makeSliceHull(a, 0.0, b, 4.0);
  const double mid = sliceCrossSection(a, b, 0.5).area();
  EXPECT_NEAR(hull->computeVolume(), 4.0 / 6.0 * (a.area() + 4.0 * mid + b.area()), 1e-9);
}

// A 2 m square moving 10 m east over 10 s.
std::shared_ptr<const SpaceTimeField> movingSquare(double radius) {
  MovingObstacle o;
  o.times = {0.0, 10.0};
  o.spaces = {square(0, 0, 2), square(10, 0, 2)};
  return std::make_shared<SpaceTimeField>(std::vector<MovingObstacle>{o}, radius,
                                          /*time_scale=*/1.0, /*horizon=*/10.0);
}

TEST(SpaceTime, PointQueriesFollowTheMovingSpace) {
  const auto field = movingSquare(0.5);
  const SpaceTimeField& f = *field;
  EXPECT_FALSE(f.isFree(Point2(1, 1), 0.0));
  EXPECT_TRUE(f.isFree(Point2(1, 1), 5.0));  // the square is at x in [5, 7] then
  EXPECT_FALSE(f.isFree(Point2(6, 1), 5.0));
  EXPECT_FALSE(f.isFree(Point2(7.3, 1), 5.0));  // 0.3 m from its edge, radius 0.5
  EXPECT_TRUE(f.isFree(Point2(7.7, 1), 5.0));
  EXPECT_NEAR(f.clearance(Point2(8, 1), 5.0), 1.0 - 0.5, 1e-12);
  EXPECT_NEAR(f.clearance(Point2(6, 5), 2.5), std::hypot(6 - 4.5, 5 - 2) - 0.5, 1e-12);
}

TEST(SpaceTime, SegmentQueriesSeeTheWholeSweep) {
  const auto field = movingSquare(0.5);
  const SpaceTimeField& f = *field;
  // Standing still at x = 6 from t = 0 to 10: the square passes through.
  EXPECT_TRUE(f.isFree(Point2(6, 1), 0.0));
  EXPECT_TRUE(f.isFree(Point2(6, 1), 10.0));
  EXPECT_FALSE(f.isSegmentFree(Point2(6, 1), 0.0, Point2(6, 1), 10.0));
  // Crossing the square's lane after it has passed, and well before it arrives: free.
  EXPECT_TRUE(f.isSegmentFree(Point2(3, -3), 6.0, Point2(3, 5), 9.0));
  EXPECT_TRUE(f.isSegmentFree(Point2(9, -3), 0.0, Point2(9, 5), 2.0));
  // Crossing the lane as the square goes by: blocked.
  EXPECT_FALSE(f.isSegmentFree(Point2(5.5, -3), 3.0, Point2(5.5, 5), 6.0));
  EXPECT_THROW(f.isSegmentFree(Point2(0, 0), 2.0, Point2(1, 1), 1.0), InvalidInput);
}

TEST(SpaceTime, StaticObstacleHoldsAtEveryTime) {
  MovingObstacle o;
  o.times = {0.0};
  o.spaces = {square(0, 0, 2)};
  const SpaceTimeField f({o}, 0.5, 1.0, 10.0);
  for (double t : {0.0, 3.0, 10.0})
    EXPECT_FALSE(f.isFree(Point2(1, 1), t));
  EXPECT_TRUE(f.isFree(Point2(4, 1), 5.0));
}

TEST(SpaceTime, FieldRefusesBadSlices) {
  MovingObstacle o;
  o.times = {0.0, 5.0};  // does not reach the horizon
  o.spaces = {square(0, 0, 2), square(1, 0, 2)};
  EXPECT_THROW(SpaceTimeField({o}, 0.5, 1.0, 10.0), InvalidInput);
  o.times = {0.0, 0.0};
  EXPECT_THROW(SpaceTimeField({o}, 0.5, 1.0, 0.0), InvalidInput);
  EXPECT_THROW(SpaceTimeField({}, -1.0, 1.0, 1.0), InvalidInput);
}

// An obstacle that leaves (MovingObstacle::until): the square standing at the origin until 4 s.
TEST(SpaceTime, AnObstacleThatLeavesIsAbsentAfterItsLastSlice) {
  MovingObstacle o;
  o.times = {0.0, 2.0, 4.0};
  o.spaces = {square(0, 0, 2), square(0, 0, 2), square(0, 0, 2)};
  o.until = 4.0;
  const SpaceTimeField f({o}, 0.5, 1.0, 10.0);
  EXPECT_FALSE(f.isFree(Point2(1, 1), 0.0));
  EXPECT_FALSE(f.isFree(Point2(1, 1), 4.0));
  EXPECT_TRUE(f.isFree(Point2(1, 1), 4.5));
  EXPECT_TRUE(f.isFree(Point2(1, 1), 10.0));
  // Through the square's place: blocked while it is there, free once it has left.
  EXPECT_FALSE(f.isSegmentFree(Point2(-3, 1), 3.0, Point2(5, 1), 5.0));
  EXPECT_TRUE(f.isSegmentFree(Point2(-3, 1), 4.1, Point2(5, 1), 6.0));
  EXPECT_EQ(f.crossSections(3.0).size(), 1u);
  EXPECT_TRUE(f.crossSections(5.0).empty());
  EXPECT_EQ(f.clearance(Point2(1, 1), 5.0), std::numeric_limits<double>::infinity());
  EXPECT_THROW(crossSectionAt(o, 5.0), InvalidInput);
  // Its last slice must be at its leaving, and a static obstacle cannot leave.
  MovingObstacle bad = o;
  bad.until = 3.0;
  EXPECT_THROW(SpaceTimeField({bad}, 0.5, 1.0, 10.0), InvalidInput);
  MovingObstacle standing;
  standing.times = {0.0};
  standing.spaces = {square(0, 0, 2)};
  standing.until = 4.0;
  EXPECT_THROW(SpaceTimeField({standing}, 0.5, 1.0, 10.0), InvalidInput);
}

struct Problem {
  std::shared_ptr<SpaceTimeStateSpace> space;
  std::shared_ptr<ompl::geometric::SimpleSetup> ss;
  std::shared_ptr<SpaceTimeMotionValidator> motion;
};

Problem setUp(std::shared_ptr<const SpaceTimeField> field, double speed) {
  Problem p;
  p.space = std::make_shared<SpaceTimeStateSpace>(-10, 20, -10, 10, field->horizon(), speed);
  auto seeds = std::make_shared<SeedSequence>();
  seeds->reset(7);
  const Point2 start(-5, 1), goal(15, 1);
  const SpaceTimeExtent extent = p.space->extent();
  p.space->setStateSamplerAllocator([seeds, extent, start, goal](const ompl::base::StateSpace* s) {
    return std::make_shared<SpaceTimeSampler>(s, extent, start, goal, seeds->next());
  });
  p.ss = std::make_shared<ompl::geometric::SimpleSetup>(p.space);
  auto si = p.ss->getSpaceInformation();
  si->setStateValidityChecker(std::make_shared<SpaceTimeValidityChecker>(si, field));
  p.motion = std::make_shared<SpaceTimeMotionValidator>(si, field, speed);
  si->setMotionValidator(p.motion);
  ompl::base::ScopedState<> s(p.space);
  s[0] = start.x(), s[1] = start.y(), s[2] = 0.0;
  p.ss->addStartState(s);
  p.ss->setGoal(std::make_shared<SpaceTimeGoal>(si, extent, start, goal, 0.5, seeds));
  p.ss->setPlanner(std::make_shared<ompl::geometric::RRT>(si));
  p.ss->setup();
  return p;
}

TEST(SpaceTime, MotionValidatorEnforcesForwardTimeAndSpeed) {
  const auto field = movingSquare(0.5);
  Problem p = setUp(field, 2.0);
  ompl::base::ScopedState<> a(p.space), b(p.space);
  a[0] = -5, a[1] = 5, a[2] = 1.0;
  b[0] = -1, b[1] = 5, b[2] = 3.0;  // 4 m in 2 s: exactly the bound
  EXPECT_TRUE(p.motion->checkMotion(a.get(), b.get()));
  b[2] = 2.9;  // faster than 2 m/s
  EXPECT_FALSE(p.motion->checkMotion(a.get(), b.get()));
  b[2] = 1.0;  // no time passes
  EXPECT_FALSE(p.motion->checkMotion(a.get(), b.get()));
  EXPECT_FALSE(p.motion->checkMotion(b.get(), a.get()));  // backwards
  std::pair<ompl::base::State*, double> last(nullptr, 1.0);
  EXPECT_FALSE(p.motion->checkMotion(b.get(), a.get(), last));
  EXPECT_EQ(last.second, 0.0);
}

// The ego (1 m/s bound) must cross the square's lane: the plan goes forward in time, respects
// the speed bound on every segment and is free of the space at every instant.
TEST(SpaceTime, OmplPlansAroundAMovingObstacle) {
  MovingObstacle o;
  o.times = {0.0, 40.0};
  o.spaces = {square(-2, -8, 6), square(-2, 8, 6)};  // a 6 m block sweeping north over 40 s
  const auto field =
      std::make_shared<SpaceTimeField>(std::vector<MovingObstacle>{o}, 0.5, 1.0, 40.0);
  Problem p = setUp(field, 1.0);
  // a budget of termination checks (about one per iteration), not of seconds
  ASSERT_EQ(p.ss->solve(test::evaluations(500000)), ompl::base::PlannerStatus::EXACT_SOLUTION);
  auto& path = p.ss->getSolutionPath();
  path.interpolate(400);
  const auto& states = path.getStates();
  for (std::size_t k = 0; k < states.size(); ++k) {
    const double* v = states[k]->as<SpaceTimeStateSpace::StateType>()->values;
    EXPECT_GT(field->clearance(Point2(v[0], v[1]), v[2]), -1e-9) << "state " << k;
    if (k > 0) {
      const double* u = states[k - 1]->as<SpaceTimeStateSpace::StateType>()->values;
      EXPECT_GT(v[2], u[2]);
      EXPECT_LE(std::hypot(v[0] - u[0], v[1] - u[1]), (v[2] - u[2]) * (1.0 + 1e-6));
    }
  }
}

TEST(Flight, WilsonUpperBoundKnownValues) {
  EXPECT_NEAR(wilsonUpper95(0, 100), 0.0370, 1e-4);  // 1.96^2 / (100 + 1.96^2)
  EXPECT_NEAR(wilsonUpper95(5, 100), 0.1118, 1e-4);
  EXPECT_EQ(wilsonUpper95(0, 0), 1.0);
}

// An ego flown along a straight timed path past a standing obstacle: the Box2D sensor reports a
// loss exactly when the path comes within the separation radius.
TEST(Flight, LossOfSeparationMatchesGeometry) {
  const std::vector<Waypoint> plan = timeAtSpeed({Point2(0, 0), Point2(100, 0)}, 10.0);
  FlightConfig c;
  c.separation = 5.0;
  c.acceleration = 20.0;
  c.goal_tolerance = 1.0;
  for (const auto& [offset, loss] : {std::pair{3.5, true}, std::pair{6.5, false}}) {
    ObstacleTrack tr;
    tr.positions = {Point2(50, offset)};
    const FlightResult r = flyEpisode(plan, {tr}, c);
    EXPECT_EQ(r.loss, loss) << offset;
    EXPECT_TRUE(r.reached);
    EXPECT_EQ(r.min_distance < 5.0, loss) << r.min_distance;
  }
  // A moving obstacle that crosses the path just as the ego passes.
  ObstacleTrack cross;
  cross.dt = 1.0;
  for (int k = 0; k <= 20; ++k)
    cross.positions.emplace_back(50.0, -10.0 + 2.0 * k);  // at (50, 0) at t = 5 s, with the ego
  const FlightResult hit = flyEpisode(plan, {cross}, c);
  EXPECT_TRUE(hit.loss);
  // The same obstacle leaving at 4 s, before it reaches the path: no loss, and its nearest
  // distance is taken while it was there only (it ends 2 m short of the path, the ego 10 m away).
  ObstacleTrack gone = cross;
  gone.until = 4.0;
  const FlightResult missed = flyEpisode(plan, {gone}, c);
  EXPECT_FALSE(missed.loss);
  EXPECT_GT(missed.min_distance, 5.0);
  // Leaving at 6 s, after it crossed the path with the ego: the loss stands.
  gone.until = 6.0;
  EXPECT_TRUE(flyEpisode(plan, {gone}, c).loss);
  ObstacleTrack standing;
  standing.positions = {Point2(50, 0)};
  standing.until = 1.0;
  EXPECT_THROW(flyEpisode(plan, {standing}, c), InvalidInput);
}

// Bodies only near the ego (FlightConfig::activation) fly the flight of every body present all
// along, bit for bit: random standing, crossing and fast obstacles (faster than Box2D's largest
// translation a step, so their bodies lag their tracks and a body created at the track's position
// instead of where Box2D would have put it would touch, or miss, elsewhere).
TEST(Flight, BodiesOnlyNearTheEgoFlyTheSameFlight) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<Waypoint> plan =
      timeAtSpeed({Point2(0, 0), Point2(100, 20), Point2(200, 0)}, 10.0);
  FlightConfig lazy;
  lazy.separation = 2.0;
  lazy.acceleration = 20.0;
  FlightConfig all = lazy;
  all.activation = 0.0;
  int losses = 0, fast_losses = 0;
  for (int episode = 0; episode < 60; ++episode) {
    std::vector<ObstacleTrack> tracks;
    for (int k = 0; k < 40; ++k) {
      ObstacleTrack tr;
      const double x = 220.0 * u(rng), y = x < 100 ? 0.2 * x : 40.0 - 0.2 * x;  // the path's
      const int kind = k % 3;
      if (kind == 0) {  // standing near the path
        tr.positions = {Point2(x, y + 60.0 * (u(rng) - 0.5))};
      } else {  // crossing: slowly, or jumping 60-250 m a second (3-12 m a step)
        tr.dt = 1.0;
        const double speed = kind == 1 ? 2.0 + 6.0 * u(rng) : 60.0 + 190.0 * u(rng);
        const double a = 2.0 * std::numbers::pi * u(rng);
        Point2 at(x, y + 60.0 * (u(rng) - 0.5));
        for (int s = 0; s <= 30; ++s) {
          tr.positions.push_back(at);
          at += speed * Point2(std::cos(a + 0.3 * s), std::sin(a + 0.3 * s));
        }
      }
      tracks.push_back(tr);
    }
    const FlightResult a = flyEpisode(plan, tracks, lazy);
    const FlightResult b = flyEpisode(plan, tracks, all);
    ASSERT_EQ(a.loss, b.loss) << episode;
    ASSERT_EQ(a.min_distance, b.min_distance) << episode;
    ASSERT_EQ(a.max_tracking_error, b.max_tracking_error) << episode;
    ASSERT_EQ(a.reached, b.reached) << episode;
    ASSERT_EQ(a.duration, b.duration) << episode;
    ASSERT_EQ(a.length, b.length) << episode;
    losses += a.loss;
    // A loss that only a fast obstacle caused: the same flight without the standing and slow ones.
    std::vector<ObstacleTrack> fast;
    for (std::size_t k = 2; k < tracks.size(); k += 3)
      fast.push_back(tracks[k]);
    const FlightResult fa = flyEpisode(plan, fast, lazy), fb = flyEpisode(plan, fast, all);
    ASSERT_EQ(fa.loss, fb.loss) << episode;
    fast_losses += fa.loss;
  }
  EXPECT_GT(losses, 0);  // both answers occur
  EXPECT_LT(losses, 60);
  EXPECT_GT(fast_losses, 0);
}

}  // namespace
}  // namespace obspace::experiments

namespace obspace::experiments {
namespace {

// The space-time validator's last valid state: a static square (a prism over all times) entered
// at a known fraction of a forward, speed-feasible motion.
TEST(SpaceTime, MotionValidatorFindsTheLastValidFraction) {
  const double r = 0.5;
  MovingObstacle o;
  o.times = {0.0};
  o.spaces = {square(4, -1, 2)};
  const auto field = std::make_shared<SpaceTimeField>(std::vector<MovingObstacle>{o}, r, 1.0, 20.0);
  auto space = std::make_shared<SpaceTimeStateSpace>(-20, 20, -20, 20, 20.0, 1.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<SpaceTimeValidityChecker>(si, field));
  auto motion = std::make_shared<SpaceTimeMotionValidator>(si, field, 1.0);
  si->setMotionValidator(motion);
  si->setup();
  ompl::base::ScopedState<> a(space), b(space), last_state(space);
  a[0] = 0, a[1] = 0, a[2] = 2.0;
  b[0] = 10, b[1] = 0, b[2] = 14.0;  // 10 m in 12 s: within the 1 m/s bound
  std::pair<ompl::base::State*, double> last(last_state.get(), -1.0);
  EXPECT_FALSE(motion->checkMotion(a.get(), b.get(), last));
  // The disc is checked exactly (tubes.hpp): contact when the centre is r before the face at 4.
  const double expected = (4.0 - r) / 10.0;
  EXPECT_GT(last.second, 0.0);
  EXPECT_LT(last.second, 1.0);
  EXPECT_NEAR(last.second, expected, 1e-6);
  EXPECT_NEAR(last_state[0], 10.0 * last.second, 1e-9);
  EXPECT_NEAR(last_state[2], 2.0 + 12.0 * last.second, 1e-9);
  const double f = last.second;
  EXPECT_TRUE(field->isSegmentFree(Point2(0, 0), 2.0, Point2(10 * f, 0), 2.0 + 12 * f));
  EXPECT_FALSE(field->isSegmentFree(Point2(0, 0), 2.0, Point2(10 * f + 1e-4, 0), 2.0 + 12 * f));
}

}  // namespace
}  // namespace obspace::experiments

namespace obspace::experiments {
namespace {

TEST(SpaceTime, MatchPartsJoinsNearestPartsAndSplitsToAll) {
  const ObstacleSpace one(test::square(0, 0, 2));
  const ObstacleSpace two({test::square(-10, 0, 2), test::square(10, 0, 2)});
  const ObstacleSpace two_later({test::square(-12, 0, 2), test::square(12, 0, 2)});
  using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;
  EXPECT_EQ(matchParts(one, one), (Pairs{{0, 0}}));
  EXPECT_EQ(matchParts(one, two), (Pairs{{0, 0}, {0, 1}}));  // a split joins the part to both
  EXPECT_EQ(matchParts(two, one), (Pairs{{0, 0}, {1, 0}}));
  EXPECT_EQ(matchParts(two, two_later), (Pairs{{0, 0}, {1, 1}}));  // modes persist
}

TEST(SpaceTime, TubesOfPartsLeaveTheGapBetweenModesFree) {
  // One part that splits into two modes moving apart: the gap opens.
  MovingObstacle o;
  o.times = {0.0, 10.0, 20.0};
  o.spaces = {ObstacleSpace(test::square(-1, -1, 2)),
              ObstacleSpace({test::square(-6, -1, 2), test::square(4, -1, 2)}),
              ObstacleSpace({test::square(-11, -1, 2), test::square(9, -1, 2)})};
  const SpaceTimeField f({o}, 0.5, 1.0, 20.0);
  EXPECT_FALSE(f.isFree(Point2(0, 0), 0.0));
  EXPECT_TRUE(f.isFree(Point2(0, 0), 15.0));      // between the two tubes
  EXPECT_FALSE(f.isFree(Point2(-7.5, 0), 15.0));  // inside the left mode's tube
  EXPECT_FALSE(f.isFree(Point2(7.5, 0), 15.0));
  EXPECT_FALSE(f.isFree(Point2(2.5, 0), 5.0));  // the split: hull of the part and the right mode
  const std::vector<ObstacleSpace> cs = f.crossSections(15.0);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].size(), 2u);
  EXPECT_NEAR(f.clearance(Point2(0, 0), 15.0), 6.5 - 0.5, 1e-9);  // parts at x <= -6.5, >= 6.5
  // The hull of each slice (what one polygon per slice would give) blocks the gap.
  MovingObstacle hull = o;
  for (ObstacleSpace& s : hull.spaces)
    s = ObstacleSpace(s.hull());
  EXPECT_FALSE(SpaceTimeField({hull}, 0.5, 1.0, 20.0).isFree(Point2(0, 0), 15.0));
}

TEST(Planning, FieldOfPartsIsTheUnionOfItsPrisms) {
  const ObstacleSpace split({test::square(0, 0, 2), test::square(6, 0, 2)});
  const ObstacleField field(std::vector<ObstacleSpace>{split}, 0.5);
  EXPECT_FALSE(field.isFree(Point2(1, 1)));
  EXPECT_FALSE(field.isFree(Point2(7, 1)));
  EXPECT_TRUE(field.isFree(Point2(4, 1)));  // the gap: 2 m from each part
  EXPECT_NEAR(field.clearance(Point2(4, 1)), 2.0 - 0.5, 1e-9);
  EXPECT_TRUE(field.isSegmentFree(Point2(4, -5), Point2(4, 5)));
  EXPECT_FALSE(field.isSegmentFree(Point2(-1, 1), Point2(9, 1)));
}

}  // namespace
}  // namespace obspace::experiments
