// Traffic scenes (traffic.hpp): reproducible, valid, and conflict-rich by construction; the
// sweep's summary over scenes. Airspace scenes (airspace.hpp): reproducible and valid.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

#include <obspace/experiments/airspace.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/experiments/traffic.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "scene_runtime.hpp"

namespace obspace::experiments {
namespace {

TrafficConfig aircraftOnly() {
  TrafficConfig c;
  c.aircraft = 2;
  c.departures = 0;  // behavior instances fit a GMM each: kept to one test
  return c;
}

TEST(Traffic, ScenesAreReproducibleAndValid) {
  const TrafficConfig c = aircraftOnly();
  const TrafficScene a = makeTrafficScene(c, 3), b = makeTrafficScene(c, 3);
  EXPECT_EQ(a.yaml, b.yaml);
  EXPECT_NE(a.yaml, makeTrafficScene(c, 4).yaml);
  Scene s = test::parseScene(a.yaml, "traffic 3");
  EXPECT_NO_THROW(buildSceneObstacles(s));
  EXPECT_EQ(s.name, "traffic_3");
  ASSERT_EQ(s.obstacles.size(), 2u);
  ASSERT_EQ(a.instances.size(), 2u);  // the generator's instances are the scene's own
  EXPECT_EQ(a.instances[1]->describe(), s.obstacles[1].built->describe());
  EXPECT_EQ(s.planner, "STRRTstar");
  EXPECT_EQ(s.plan_iterations, c.iterations);
  EXPECT_FALSE(s.fixedWing());
  TrafficConfig fw = c;
  fw.fixed_wing = true;
  fw.aircraft = 1;
  const Scene f = test::parseScene(makeTrafficScene(fw, 3).yaml, "traffic fw 3");
  EXPECT_TRUE(f.fixedWing());
  EXPECT_EQ(f.obstacles.front().instance, s.obstacles.front().instance);  // same traffic
}

// The airspace generator: the same text for the same number, a valid scene of standing sensor
// obstacles spread over the area and clear of the start and goal, its config checked.
TEST(Airspace, ScenesAreReproducibleValidAndSpread) {
  AirspaceConfig c;
  c.obstacles = 400;
  const std::string a = makeAirspaceScene(c, 2);
  EXPECT_EQ(a, makeAirspaceScene(c, 2));
  EXPECT_NE(a, makeAirspaceScene(c, 3));
  Scene s = test::parseScene(a, "airspace 2");
  EXPECT_NO_THROW(buildSceneObstacles(s));
  EXPECT_EQ(s.name, "airspace_400_2");
  ASSERT_EQ(s.obstacles.size(), 400u);
  EXPECT_TRUE(s.fixedWing());
  EXPECT_FALSE(s.moving());
  EXPECT_EQ(s.planner, "RRTConnect");
  EXPECT_EQ(s.plan_iterations, 3000000u);  // the planar default
  EXPECT_DOUBLE_EQ(s.plan_range, 2000.0);  // the mean free path of 400 obstacles, capped
  int quadrant[4] = {0, 0, 0, 0};
  for (const SceneObstacle& o : s.obstacles) {
    EXPECT_EQ(o.family, "sensor");
    EXPECT_GE((o.position - s.start).norm(), 500.0);
    EXPECT_GE((o.position - s.goal).norm(), 500.0);
    EXPECT_LE(o.position.cwiseAbs().maxCoeff(), 5000.0);
    ++quadrant[(o.position.x() > 0) + 2 * (o.position.y() > 0)];
  }
  for (int q : quadrant)  // uniform: about 100 a quadrant
    EXPECT_GT(q, 60);
  c.obstacles = 20000;  // 100 km^2 / (20,000 x 2 (10 m + 5 m)) = 167 m
  EXPECT_NE(makeAirspaceScene(c, 2).find("\n  range: 170 "), std::string::npos);
  c.obstacles = 0;
  EXPECT_THROW(makeAirspaceScene(c, 1), InvalidInput);
  c.obstacles = 10;
  EXPECT_THROW(makeAirspaceScene(c, 0), InvalidInput);
}

// With aircraft: the same standing obstacles, then motion-family aircraft clear of the start,
// each leaving within the window; the scene plans in space-time with STRRTstar.
TEST(Airspace, AircraftLeaveWithinTheirWindowAndKeepTheStandingObstacles) {
  AirspaceConfig c;
  c.obstacles = 300;
  const Scene standing = test::parseScene(makeAirspaceScene(c, 2), "airspace 2");
  c.aircraft = 60;
  c.leaves_min = 10.0;
  c.leaves_max = 30.0;
  Scene s = test::parseScene(makeAirspaceScene(c, 2), "airspace 2 with aircraft");
  EXPECT_NO_THROW(buildSceneObstacles(s));
  EXPECT_EQ(s.name, "airspace_300_60ac_2");
  ASSERT_EQ(s.obstacles.size(), 360u);
  EXPECT_TRUE(s.moving());
  EXPECT_TRUE(s.leaving());
  EXPECT_EQ(s.planner, "STRRTstar");
  EXPECT_EQ(s.plan_iterations, 300000u);
  EXPECT_DOUBLE_EQ(s.plan_range, 2000.0);  // the mean free path of 300 obstacles, capped
  EXPECT_DOUBLE_EQ(s.slice, 10.0);
  double lo = 1e9, hi = 0.0;
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const SceneObstacle& o = s.obstacles[i];
    if (i < 300) {
      EXPECT_EQ(o.instance, standing.obstacles[i].instance);
      EXPECT_EQ(o.position, standing.obstacles[i].position);
      EXPECT_FALSE(o.leavesEarly());
      continue;
    }
    EXPECT_EQ(o.family, "motion");
    EXPECT_GE((o.position - s.start).norm(), kAircraftClear);
    lo = std::min(lo, o.leaves), hi = std::max(hi, o.leaves);
  }
  EXPECT_GE(lo, 10.0);
  EXPECT_LE(hi, 30.0);
  EXPECT_GT(hi - lo, 15.0);  // spread over the window
  c.aircraft = 2001;
  EXPECT_THROW(makeAirspaceScene(c, 1), InvalidInput);
  c.aircraft = 5;
  c.leaves_max = 5.0;
  EXPECT_THROW(makeAirspaceScene(c, 1), InvalidInput);
}

// Every obstacle's predicted mean (fresh draws, world frame) passes the crossing point at the
// crossing time, which lies within the window of the ego's nominal time there.
TEST(Traffic, PredictedMeansCrossTheCorridorNearTheEgosTime) {
  TrafficConfig c;
  c.aircraft = 2;
  c.departures = 1;
  const TrafficScene t = makeTrafficScene(c, 7);
  Scene s = test::parseScene(t.yaml, "traffic 7");
  buildSceneObstacles(s);
  ASSERT_EQ(t.crossings.size(), 3u);
  EXPECT_EQ(t.crossings[2].family, "behavior");
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const SceneObstacle& o = s.obstacles[i];
    const TrafficCrossing& x = t.crossings[i];
    EXPECT_EQ(o.family, x.family);
    EXPECT_LE(std::abs(x.x), c.corridor);
    EXPECT_LE(std::abs(x.t - trafficNominalTime(x.x)), c.window + 1e-9);
    scenarios::Rng rng(99 + i);
    const PointMatrix local = o.built->sampleAt(o.time_offset + x.t, 4000, rng);
    const Point2 mean = Eigen::Rotation2D<double>(o.rotation) *
                            (Point2(local.colwise().mean().transpose()) - o.built->anchor()) +
                        o.position;
    EXPECT_LT((mean - Point2(x.x, 0.0)).norm(), 60.0) << i << ": " << mean.transpose();
  }
}

// The bundled traffic scenes are the generator's scene 1 with its defaults
// (scripts/traffic_scenes.sh), byte for byte.
TEST(Traffic, BundledScenesAreTheGeneratorsFirstScene) {
  for (const bool fw : {false, true}) {
    const std::string path = std::string(OBSPACE_SOURCE_DIR) + "/scenarios/scenes/traffic_" +
                             (fw ? "fw_" : "") + "1.yaml";
    std::ifstream in(path);
    ASSERT_TRUE(in) << path;
    std::ostringstream text;
    text << in.rdbuf();
    TrafficConfig c;
    c.fixed_wing = fw;
    EXPECT_EQ(text.str(), makeTrafficScene(c, 1).yaml) << path << ": run scripts/traffic_scenes.sh";
  }
}

TEST(Traffic, ConfigOutOfRangeIsRefused) {
  TrafficConfig c = aircraftOnly();
  EXPECT_THROW(makeTrafficScene(c, 0), InvalidInput);
  c.aircraft = 0;
  EXPECT_THROW(makeTrafficScene(c, 1), InvalidInput);  // no obstacle
  c = aircraftOnly();
  c.window = -1.0;
  EXPECT_THROW(makeTrafficScene(c, 1), InvalidInput);
  c = aircraftOnly();
  c.corridor = 4500.0;
  EXPECT_THROW(makeTrafficScene(c, 1), InvalidInput);
}

MethodResult row(const std::string& method, int solved, double arrival, std::uint64_t flights,
                 std::uint64_t losses) {
  MethodResult r;
  r.method = method;
  r.runs = 5;
  r.solved = solved;
  r.arrival_time_mean = arrival;
  r.flights = flights;
  r.losses = losses;
  return r;
}

TEST(Traffic, SweepSummaryPoolsScenes) {
  const std::vector<std::vector<MethodResult>> rows = {
      {row("nn", 5, 90.0, 100, 1), row("bb", 4, 100.0, 80, 0)},
      {row("nn", 3, 120.0, 60, 0), row("bb", 5, 100.0, 100, 0)},
      {row("nn", 4, 80.0, 80, 0), row("bb", 0, 0.0, 0, 0)}};
  const std::vector<SweepMethod> s = summariseSweep(rows, {11, 12, 13});
  ASSERT_EQ(s.size(), 2u);
  const SweepMethod& nn = s[0];
  EXPECT_EQ(nn.solved, 12);
  EXPECT_EQ(nn.runs, 15);
  EXPECT_EQ(nn.worst_solve_deficit, 2);
  EXPECT_EQ(nn.worst_solve_scene, 12u);
  EXPECT_EQ(nn.ratio_scenes, 2);  // scene 13: bb solved none
  EXPECT_NEAR(nn.ratio_mean, 1.05, 1e-12);
  EXPECT_NEAR(nn.ratio_worst, 1.2, 1e-12);
  EXPECT_EQ(nn.worst_ratio_scene, 12u);
  const double half = 12.706 * std::sqrt(2.0 * 0.15 * 0.15) / std::sqrt(2.0);
  EXPECT_NEAR(nn.ratio_lo, 1.05 - half, 1e-9);
  EXPECT_NEAR(nn.ratio_hi, 1.05 + half, 1e-9);
  EXPECT_EQ(nn.flights, 240u);
  EXPECT_EQ(nn.losses, 1u);
  EXPECT_NEAR(nn.los_upper95, wilsonUpper95(1, 240), 1e-15);
  EXPECT_EQ(s[1].worst_solve_deficit, 0);
  EXPECT_NEAR(s[1].ratio_mean, 1.0, 1e-12);
  EXPECT_THROW(summariseSweep(rows, {11, 12, 13}, "ilp"), InvalidInput);
  EXPECT_NEAR(studentT975(19), 2.093, 1e-12);
  EXPECT_NEAR(studentT975(200), 1.972, 1e-12);
}

}  // namespace
}  // namespace obspace::experiments
