// The scene runner's stages, one at a time (runScene chains them; test_cli runs it whole).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <type_traits>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>

#include <obspace/collision/collision.hpp>
#include <obspace/collision/strrtstar.hpp>
#include <obspace/experiments/dataset.hpp>
#include <obspace/experiments/problem.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "scene_runtime.hpp"
#include "test_util.hpp"

namespace obspace::experiments {
namespace {

const std::string kSmall = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_small.yaml";
const std::string kMoving = std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_moving.yaml";

TEST(Runner, PlacingMapsTheAnchorToThePositionAndRotates) {
  Scene scene = test::loadScene(kSmall);
  scene.obstacles[0].rotation = std::numbers::pi / 2;
  const std::vector<PlacedObstacle> placed = placeObstacles(scene);
  ASSERT_EQ(placed.size(), 2u);
  const PlacedObstacle& o = placed[0];
  PointMatrix local(2, 2);
  local.row(0) = o.instance->anchor().transpose();
  local.row(1) = (o.instance->anchor() + Point2(1.0, 0.0)).transpose();
  const PointMatrix world = o.toWorld(local);
  EXPECT_NEAR((Point2(world.row(0).transpose()) - o.spec.position).norm(), 0.0, 1e-12);
  // One metre along +x in the instance is one metre along +y in the world after 90 degrees.
  EXPECT_NEAR(world(1, 0) - world(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(world(1, 1) - world(0, 1), 1.0, 1e-12);
}

TEST(Runner, VisibleSamplesAreSeededPerObstacleAndSlice) {
  const Scene scene = test::loadScene(kMoving);
  const auto placed = placeObstacles(scene);
  const std::vector<double> times = scene.sliceTimes();
  const auto a = drawVisible(placed, times, 3), b = drawVisible(placed, times, 3);
  const auto c = drawVisible(placed, times, 4);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(a[0].size(), times.size());  // a moving obstacle: one set per slice
  EXPECT_EQ(a[0][0].rows(), scene.obstacles[0].visible);
  EXPECT_TRUE(a[0][2].isApprox(b[0][2]));
  EXPECT_FALSE(a[0][2].isApprox(c[0][2]));
  // The obstacle moves: its samples' centre moves between slices.
  const Point2 m0 = a[0].front().colwise().mean().transpose();
  const Point2 m1 = a[0].back().colwise().mean().transpose();
  EXPECT_GT((m1 - m0).norm(), 100.0);
  const Scene still = test::loadScene(kSmall);
  EXPECT_EQ(drawVisible(placeObstacles(still), {0.0, 5.0}, 3)[1].size(), 1u);  // static: one set
}

// obspace::planning, the namespace before 0.4.0, still names the collision and experiments
// libraries' declarations, and obspace::scenarios the dataset's (deprecated until 0.5.0).
TEST(Runner, TheNamespacesBefore040StillName) {
  static_assert(std::is_same_v<obspace::planning::ObstacleField, collision::ObstacleField>);
  static_assert(std::is_same_v<obspace::planning::Scene, experiments::Scene>);
  static_assert(std::is_same_v<obspace::scenarios::DatasetSpec, experiments::DatasetSpec>);
  const obspace::planning::Scene s = obspace::planning::loadScene(kSmall);
  EXPECT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(obspace::planning::placeObstacles(s).size(), 2u);
}

TEST(Runner, GeneratorsAreBuiltOncePerMethodAndSpacesMatchThem) {
  const Scene scene = test::loadScene(kSmall);  // two sensor obstacles
  const auto placed = placeObstacles(scene);
  const GeneratorSet generators(builtinGenerators(), {"bb", "gauss"}, placed);
  EXPECT_EQ(generators.built(), 2u);  // not one per obstacle
  const auto visible = drawVisible(placed, {0.0}, 1);
  const MethodResult row = buildSpaces("gauss", generators, 1, visible, {0.0}, scene.alpha);
  ASSERT_EQ(row.spaces.size(), 2u);
  const ConvexPolygon direct = makeGenerator("gauss")->generate(Samples(visible[1][0]), 0.9);
  EXPECT_NEAR(row.spaces[1].spaces[0].area(), direct.area(), 1e-12);
  EXPECT_NEAR(row.space_area_mean,
              0.5 * (row.spaces[0].spaces[0].area() + row.spaces[1].spaces[0].area()), 1e-9);
  try {
    GeneratorSet(builtinGenerators(), {"bb", "nope"}, placed);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("unknown method 'nope'"), std::string::npos);
  }
}

TEST(Runner, TruthsAndFlightsAreDeterministicWhateverTheThreads) {
  const Scene scene = test::loadScene(kSmall);
  const auto placed = placeObstacles(scene);
  const auto tracks = realiseTruths(scene, placed, 6, 9);
  ASSERT_EQ(tracks.size(), 6u);
  ASSERT_EQ(tracks[0].size(), 2u);
  EXPECT_EQ(tracks[0][0].positions.size(), 1u);  // static obstacles stand still
  EXPECT_FALSE(tracks[0][0].positions[0].isApprox(tracks[1][0].positions[0]));
  const std::vector<Waypoint> plan =
      timeAtSpeed({scene.start, Point2(0.0, 5.5), scene.goal}, scene.speed);
  const FlightConfig flight = flightConfig(scene);
  const FlightSummary one = flyPlan(plan, tracks, flight, 1);
  const FlightSummary three = flyPlan(plan, tracks, flight, 3);
  EXPECT_EQ(one.flights, 6u);
  EXPECT_EQ(one.losses, three.losses);
  EXPECT_EQ(one.min_distance, three.min_distance);
  EXPECT_EQ(one.max_tracking_error, three.max_tracking_error);
  // A failing flight fails the call with its message (never std::terminate).
  std::vector<std::vector<ObstacleTrack>> broken = tracks;
  broken[4][1].positions.clear();
  try {
    flyPlan(plan, broken, flight, 2);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle track without positions"), std::string::npos);
  }
}

TEST(Runner, ProblemSwitchesFieldsAndRestartsItsDraws) {
  Scene scene = test::loadScene(kSmall);
  MovingObstacle blocking{{0.0}, {test::square(-1, -1, 2)}},
      elsewhere{{0.0}, {test::square(7, 4, 1)}};
  const auto problem = makePlanningProblem(scene, {{blocking}, {elsewhere}});
  EXPECT_FALSE(problem->spaceTime());
  EXPECT_EQ(problem->fieldCount(), 2u);
  auto& ss = problem->setup();
  ompl::base::ScopedState<> centre(ss.getStateSpace());
  centre[0] = 0.0, centre[1] = 0.0;
  problem->useField(0);
  EXPECT_FALSE(ss.getSpaceInformation()->isValid(centre.get()));
  problem->useField(1);
  EXPECT_TRUE(ss.getSpaceInformation()->isValid(centre.get()));
  const std::uint32_t s1 = problem->beginRun(42);
  EXPECT_EQ(problem->stateChecks(), 0u);  // restarted
  ss.getSpaceInformation()->isValid(centre.get());
  EXPECT_EQ(problem->stateChecks(), 1u);
  EXPECT_EQ(problem->beginRun(42), s1);  // the same seed restarts the same draws
  EXPECT_NE(problem->beginRun(43), s1);
  // A straight solved path becomes timed waypoints that start and stop at rest: accelerate at
  // 80% of the limit (1.6 m/s^2) to the speed (2 m/s) in 1.25 s, cruise, brake: 3.75 s for 5 m.
  ompl::geometric::PathGeometric path(ss.getSpaceInformation());
  ompl::base::ScopedState<> a(ss.getStateSpace()), b(ss.getStateSpace());
  a[0] = -9, a[1] = 0, b[0] = -5, b[1] = 3;
  path.append(a.get());
  path.append(b.get());
  const std::vector<Waypoint> w = problem->waypoints(path);
  ASSERT_GT(w.size(), 2u);
  EXPECT_NEAR(w.back().t, 3.75, 1e-12);
  EXPECT_NEAR(planarLength(w), 5.0, 1e-9);
  for (std::size_t k = 1; k < w.size(); ++k)
    EXPECT_LE((w[k].p - w[k - 1].p).norm() / (w[k].t - w[k - 1].t), scene.speed + 1e-9);
  EXPECT_TRUE(makePlanningProblem(test::loadScene(kMoving),
                                  {{MovingObstacle{{0.0}, {test::square(0, 0, 1)}}}})
                  ->spaceTime());
}

TEST(Runner, ShortcutStraightensAFreeDetour) {
  const Scene scene = test::loadScene(kSmall);
  const auto problem =
      makePlanningProblem(scene, {{MovingObstacle{{0.0}, {test::square(8, 4, 1)}}}});
  const auto si = problem->setup().getSpaceInformation();
  ompl::geometric::PathGeometric path(si);
  ompl::base::ScopedState<> s(si->getStateSpace());
  for (const auto& [x, y] :
       {std::pair{-9.0, 0.0}, {-5.0, 4.0}, {0.0, -4.0}, {5.0, 4.0}, {9.0, 0.0}}) {
    s[0] = x, s[1] = y;
    path.append(s.get());
  }
  shortcutPath(path);
  EXPECT_EQ(path.getStateCount(), 2u);  // nothing in between: one straight motion
  EXPECT_NEAR(path.length(), 18.0, 1e-9);
}

TEST(Runner, SummariseGivesMeansSpreadAndWilsonBound) {
  MethodResult row;
  row.runs = 4;
  row.solved = 3;
  row.flights = 300;
  row.losses = 3;
  RunTotals t;
  t.length = 30.0 + 32.0 + 34.0;
  t.length_sq = 900.0 + 1024.0 + 1156.0;
  t.ms = 400.0;
  summarise(row, t);
  EXPECT_NEAR(row.path_length_mean, 32.0, 1e-12);
  EXPECT_NEAR(row.path_length_std, 2.0, 1e-9);
  EXPECT_NEAR(row.plan_ms_mean, 100.0, 1e-12);
  EXPECT_NEAR(row.los_rate, 0.01, 1e-12);
  EXPECT_NEAR(row.los_upper95, wilsonUpper95(3, 300), 1e-15);
}

// The corner rule: a straight continuation needs nothing; a turn fits when its blend (|dv| / a
// seconds) takes at most each motion's duration, and then both motions are checked with the disc
// grown by the blend's stray |dv|^2 / (8 a) plus the rule's margin.
TEST(Runner, CornerRuleAllowsWhatABlendCanFly) {
  std::vector<double> margins;
  bool clear = true;
  const CornerRule rule(2.0, 0.25, [&](const Point2&, double, const Point2&, double, double m) {
    margins.push_back(m);
    return clear;
  });
  const Point2 a(0.0, 0.0), b(100.0, 0.0);
  EXPECT_TRUE(rule.allows(a, 0.0, b, 10.0, Point2(150.0, 0.0), 15.0));  // 10 m/s on
  EXPECT_TRUE(margins.empty());
  // 10 m/s east, then 10 m/s north: |dv| = 14.1 m/s, a blend of 7.07 s.
  EXPECT_TRUE(rule.allows(a, 0.0, b, 10.0, Point2(100.0, 80.0), 18.0));
  ASSERT_EQ(margins.size(), 2u);
  EXPECT_NEAR(margins[0], 200.0 / 16.0 + 0.25, 1e-9);
  EXPECT_EQ(margins[0], margins[1]);
  EXPECT_FALSE(rule.allows(a, 0.0, b, 10.0, Point2(100.0, 60.0), 16.0));  // 6 s < 7.07 s
  EXPECT_EQ(margins.size(), 2u);  // refused before any clearance check
  clear = false;
  EXPECT_FALSE(rule.allows(a, 0.0, b, 10.0, Point2(100.0, 80.0), 18.0));
  EXPECT_FALSE(rule.allows(a, 0.0, b, 0.0, Point2(100.0, 80.0), 18.0));  // not forward in time
  EXPECT_THROW(CornerRule(0.0, 0.0, [](auto&&...) { return true; }), InvalidInput);
  EXPECT_THROW(CornerRule(1.0, 0.0, {}), InvalidInput);
}

// The holonomic moving test scene planned by STRRTstar on 20,000 iterations, repetitions runs.
Scene movingSpaceTimeScene(int repetitions) {
  Scene scene = test::loadScene(kMoving);
  scene.planner = "STRRTstar";
  scene.plan_iterations = 20000;
  scene.repetitions = repetitions;
  return scene;
}

// Holonomic space-time plans are flown as planned (issue 22): STRRTstar's plans obey the corner
// rule, so every plan's blends fit and are clear, its acceleration stays within the planned share
// of the limit, and the ego tracks it within a few centimetres, for every method and seed.
TEST(Runner, HolonomicSpaceTimePlansAreFlownAsPlanned) {
  const Scene scene = movingSpaceTimeScene(4);
  PlanOptions opt;
  opt.methods = {"bb", "gauss"};
  const PlanReport r = runScene(scene, opt);
  const double accel = kProfileAccelShare * scene.acceleration;
  for (const MethodResult& row : r.rows) {
    EXPECT_EQ(row.solved, 4) << row.method;
    EXPECT_EQ(row.not_flyable, 0) << row.method;
    EXPECT_EQ(row.flights, 12u) << row.method;
    EXPECT_LE(row.max_tracking_error, 0.01 * scene.separation) << row.method;
    for (const std::vector<Waypoint>& plan : row.paths) {
      ASSERT_GE(plan.size(), 3u);
      for (std::size_t k = 1; k + 1 < plan.size(); ++k) {
        const double h0 = plan[k].t - plan[k - 1].t, h1 = plan[k + 1].t - plan[k].t;
        const Point2 dv = (plan[k + 1].p - plan[k].p) / h1 - (plan[k].p - plan[k - 1].p) / h0;
        EXPECT_LE(dv.norm() / (0.5 * (h0 + h1)), accel * (1.0 + 1e-6)) << row.method << " " << k;
      }
    }
  }
}

// The scene's planner.range reaches every run's planner (OMPL's benchmark log lists the planner's
// parameters), and a planner left at its default range reports its own.
TEST(Runner, PlannerRangeReachesThePlanner) {
  Scene scene = movingSpaceTimeScene(1);
  PlanOptions opt;
  opt.methods = {"bb"};
  const PlanReport plain = runScene(scene, opt);
  scene.plan_range = 1.25;
  const PlanReport r = runScene(scene, opt);
  EXPECT_NE(r.ompl_log.find("range = 1.25\n"), std::string::npos) << r.ompl_log;
  EXPECT_EQ(plain.ompl_log.find("range = 1.25\n"), std::string::npos);
  EXPECT_NE(plain.ompl_log.find("range = "), std::string::npos);
}

// PlanOptions::flown_tracks (the HTML viewer's flown tracks) records, per solved plan, the ego's
// track in the first episode, every simulation step from the start to the goal and as close to
// the plan as the flights' tracking error, and changes no result.
TEST(Runner, FlownTracksAreRecordedWithoutChangingResults) {
  const Scene scene = movingSpaceTimeScene(2);
  PlanOptions opt;
  opt.methods = {"gauss"};
  const PlanReport plain = runScene(scene, opt);
  opt.flown_tracks = true;
  const PlanReport r = runScene(scene, opt);
  ASSERT_EQ(r.rows.size(), 1u);
  const MethodResult& row = r.rows[0];
  EXPECT_TRUE(plain.rows[0].flown.empty());
  EXPECT_EQ(row.solved, plain.rows[0].solved);
  EXPECT_EQ(row.arrival_time_mean, plain.rows[0].arrival_time_mean);
  EXPECT_EQ(row.path_length_mean, plain.rows[0].path_length_mean);
  EXPECT_EQ(row.losses, plain.rows[0].losses);
  ASSERT_EQ(row.flown.size(), row.paths.size());
  ASSERT_GT(row.solved, 0);
  const double step = flightConfig(scene).step;
  for (std::size_t i = 0; i < row.paths.size(); ++i) {
    const std::vector<Waypoint>& plan = row.paths[i];
    const std::vector<Waypoint>& track = row.flown[i];
    ASSERT_GE(track.size(), 2u);
    EXPECT_LE((track.front().p - plan.front().p).norm(), 1e-3);
    EXPECT_LE((track.back().p - plan.back().p).norm(), scene.goal_tolerance);
    for (std::size_t k = 0; k < track.size(); ++k) {
      EXPECT_NEAR(track[k].t, k * step, 1e-6);
      if (track[k].t <= plan.back().t) {
        EXPECT_LE((track[k].p - planPosition(plan, track[k].t)).norm(),
                  row.max_tracking_error + 1e-3);
      }
    }
  }
}

// A fixed-wing scene end to end: STRRTstar plans Dubins curves in (x, y, heading, t), every plan
// is flown within 10% of the separation, and its arrival time is the planned one.
TEST(Runner, FixedWingSceneFliesItsPlans) {
  const Scene scene =
      test::loadScene(std::string(OBSPACE_SOURCE_DIR) + "/tests/data/scene_moving_fw.yaml");
  PlanOptions opt;
  opt.methods = {"gauss"};
  const PlanReport r = runScene(scene, opt);
  ASSERT_EQ(r.rows.size(), 1u);
  const MethodResult& row = r.rows[0];
  EXPECT_EQ(row.solved, 2);
  EXPECT_EQ(row.not_flyable, 0);
  EXPECT_EQ(row.flights, 6u);
  EXPECT_LE(row.max_tracking_error, kTrackingLimit * scene.separation);
  EXPECT_GE(row.arrival_time_mean, 1800.0 / scene.speed - 1.0);  // no faster than straight
  EXPECT_LE(row.arrival_time_mean, scene.horizon);
  for (const std::vector<Waypoint>& plan : row.paths) {
    EXPECT_NEAR(plan.back().t, row.arrival_time_mean, 3.0 * row.arrival_time_std + 1e-9);
    for (std::size_t k = 1; k < plan.size(); ++k) {  // speeds within the ego's bounds
      const double v = (plan[k].p - plan[k - 1].p).norm() / (plan[k].t - plan[k - 1].t);
      EXPECT_LE(v, scene.speed * (1.0 + 1e-6));
      EXPECT_GE(v, scene.min_speed * 0.99);  // chords are a hair shorter than their arcs
    }
  }
}

}  // namespace
}  // namespace obspace::experiments
