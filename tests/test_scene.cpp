// Scene files: a valid scene loads with its values; each kind of bad scene is refused with a
// message that names the key.

#include <gtest/gtest.h>

#include <numbers>

#include <unistd.h>
#include <fstream>
#include <string>

#include <obspace/experiments/flight.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "scene_runtime.hpp"

namespace obspace::experiments {
namespace {

const std::string kValid = R"(name: t
alpha: 0.9
world: {x: [-10, 10], y: [-6, 6]}
ego: {start: [-9, 0], goal: [9, 0], speed: 2, separation: 0.4, acceleration: 2, goal_tolerance: 0.3}
time: {horizon: 40, slice: 40}
planner: {name: RRTConnect, iterations: 20000, repetitions: 2}
episodes: 4
obstacles:
  - {family: sensor, instance: 3, position: [-3, 0.5], visible: 60}
)";

std::string write(const std::string& text) {
  static int n = 0;
  const std::string path = ::testing::TempDir() + "obspace_scene_" + std::to_string(getpid()) +
                           "_" + std::to_string(n++) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// The message of the InvalidInput that loading throws ("" if none).
std::string errorOf(const std::string& text) {
  try {
    test::loadScene(write(text));
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, ValidSceneLoads) {
  const Scene s = test::loadScene(write(kValid));
  EXPECT_EQ(s.name, "t");
  EXPECT_DOUBLE_EQ(s.alpha, 0.9);
  EXPECT_DOUBLE_EQ(s.start.x(), -9.0);
  EXPECT_EQ(s.repetitions, 2);
  EXPECT_EQ(s.plan_iterations, 20000u);
  EXPECT_EQ(budgetText(s), "20000 iterations");
  const Scene timed = test::loadScene(write(replaced(kValid, "iterations: 20000", "time: 1.5")));
  EXPECT_EQ(timed.plan_iterations, 0u);
  EXPECT_DOUBLE_EQ(timed.plan_time, 1.5);
  EXPECT_EQ(budgetText(timed), "1.5 s");
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].family, "sensor");
  EXPECT_EQ(s.obstacles[0].visible, 60);
  EXPECT_FALSE(s.moving());
}

TEST(Scene, BundledScenesLoad) {
  for (const std::string name :
       {"sensor_field", "motion_crossing", "behavior_departures", "sensor_field_fw",
        "motion_crossing_fw", "behavior_departures_fw"}) {
    const Scene s =
        test::loadScene(std::string(OBSPACE_SOURCE_DIR) + "/scenarios/scenes/" + name + ".yaml");
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.moving(), name.find("sensor_field") == std::string::npos) << name;
    EXPECT_EQ(s.fixedWing(), name.ends_with("_fw")) << name;
    if (s.fixedWing() && s.moving()) {
      EXPECT_EQ(s.planner, "STRRTstar") << name;
    }
    EXPECT_GT(s.plan_iterations, 0u) << name << ": bundled scenes plan on iteration budgets";
  }
}

TEST(Scene, BadScenesNameTheKey) {
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {replaced(kValid, "episodes: 4", "episodes: 4\nepisode: 3"), "episode: unknown key"},
      {replaced(kValid, "speed: 2,", "sped: 2,"), "ego.sped: unknown key"},
      {replaced(kValid, "alpha: 0.9\n", ""), "alpha: missing"},
      {replaced(kValid, "alpha: 0.9", "alpha: 1.5"), "alpha: 1.5 is out of range"},
      {replaced(kValid, "alpha: 0.9", "alpha: 0"), "alpha: 0 is out of range"},
      {replaced(kValid, "alpha: 0.9", "alpha: .nan"), "alpha:"},
      {replaced(kValid, "speed: 2,", "speed: -2,"), "ego.speed: -2 is out of range"},
      {replaced(kValid, "goal: [9, 0]", "goal: [90, 0]"), "ego.goal: lies outside the world"},
      {replaced(kValid, "x: [-10, 10]", "x: [10, -10]"), "world.x: must be [low, high]"},
      {replaced(kValid, "name: RRTConnect", "name: PRM"), "planner.name: unknown planner 'PRM'"},
      {replaced(kValid, "iterations: 20000", "iterations: 20000, time: 1"),
       "planner: give one budget: iterations"},
      {replaced(kValid, "iterations: 20000, ", ""), "planner: give one budget: iterations"},
      {replaced(kValid, "iterations: 20000", "iterations: 0"),
       "planner.iterations: 0 is out of range"},
      {replaced(kValid, "iterations: 20000", "iterations: 10.5"),
       "planner.iterations: must be a whole"},
      {replaced(kValid, "repetitions: 2", "repetitions: 2.5"),
       "planner.repetitions: must be a whole"},
      {replaced(kValid, "repetitions: 2", "repetitions: 2, range: 0"),
       "planner.range: 0 is out of range"},
      {replaced(kValid, "repetitions: 2", "repetitions: 2, range: .inf"), "planner.range:"},
      {replaced(kValid, "family: sensor", "family: weather"), "obstacles[0].family"},
      {replaced(kValid, "visible: 60", "visible: 3"), "obstacles[0].visible: 3 is out of range"},
      {replaced(kValid, "visible: 60}", "visible: 60, colour: red}"),
       "obstacles[0].colour: unknown key"},
      // Found by fuzzing (tests/fuzz/corpus/scene/regression_list_as_key.yaml): a key that is
      // itself a list escaped as a yaml-cpp conversion error, not a scene error.
      {replaced(kValid, "world: {x:", "world: {[1, 2]: 0, x:"),
       "world: has a key that is not a name"},
      {replaced(kValid, "episodes: 4", "[episodes]: 4"), "scene: has a key that is not a name"},
      {replaced(kValid, "visible: 60}", "visible: 60, model: nowhere.obsnn}"),
       "obstacles[0].model: model file"},
      {replaced(kValid, "position: [-3, 0.5]", "position: [-9, 0]"),
       "obstacles[0]: overlaps the ego's start"},
      {replaced(kValid, "position: [-3, 0.5]", "position: [9, 0]"),
       "obstacles[0]: overlaps the ego's goal"},
      {replaced(kValid, "horizon: 40, slice: 40", "horizon: 4, slice: 4"),
       "time.horizon: too short"},
      {"name: [unclosed", "not a valid YAML scene"},
      {replaced(kValid, "speed: 2,", "speed: 2, model: glider,"), "ego.model: 'glider' is not"},
      {replaced(kValid, "speed: 2,", "speed: 2, turn_radius: 3,"),
       "ego.turn_radius: applies to ego.model: fixed_wing only"},
      {replaced(kValid, "speed: 2,", "speed: 2, model: fixed_wing, min_speed: 1,"),
       "ego.turn_radius: missing"},
      {replaced(kValid, "speed: 2,", "speed: 2, model: fixed_wing, turn_radius: 3,"),
       "ego.min_speed: missing"},
      {replaced(kValid, "speed: 2,", "speed: 2, model: fixed_wing, turn_radius: 3, min_speed: 2,"),
       "ego.min_speed: must be below ego.speed"},
      {replaced(kValid, "speed: 2,", "speed: 2, model: fixed_wing, turn_radius: 3, min_speed: 0,"),
       "ego.min_speed: 0 is out of range"},
      {replaced(replaced(kValid, "speed: 2,",
                         "speed: 2, model: fixed_wing, turn_radius: 0.1, min_speed: 1,"),
                "slice: 40}", "slice: 40, control_step: 0.05}"),
       "time.control_step: too coarse"},
      {replaced(replaced(kValid, "speed: 2,",
                         "speed: 2, model: fixed_wing, turn_radius: 9, "
                         "min_speed: 1,"),
                "name: RRTConnect", "name: RRTstar"),
       "planner.name: RRTstar needs a symmetric state space"},
      {replaced(kValid, "name: RRTConnect", "name: STRRTstar"),
       "planner.name: STRRTstar plans in space-time"},
      {"", "empty scene file"},
  };
  for (const Case& c : cases) {
    const std::string what = errorOf(c.text);
    EXPECT_NE(what.find(c.expected), std::string::npos)
        << "expected '" << c.expected << "' in '" << what << "'";
  }
  EXPECT_NE(errorOf("x").find("must be a mapping"), std::string::npos);
  try {
    test::loadScene("/nonexistent/scene.yaml");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
  }
}

TEST(Scene, FixedWingEgoKeys) {
  const Scene s = test::loadScene(write(replaced(
      kValid, "speed: 2,", "speed: 2, model: fixed_wing, turn_radius: 9, min_speed: 1.5,")));
  EXPECT_TRUE(s.fixedWing());
  EXPECT_DOUBLE_EQ(s.turn_radius, 9.0);
  EXPECT_DOUBLE_EQ(s.planTurnRadius(), 9.0 * kPlanTurnMargin);
  EXPECT_DOUBLE_EQ(s.min_speed, 1.5);
  EXPECT_NEAR(s.start_heading, 0.0, 1e-12);  // default: toward the goal, here +x
  const Scene h = test::loadScene(
      write(replaced(kValid, "speed: 2,",
                     "speed: 2, model: fixed_wing, turn_radius: 9, min_speed: 1.5, heading: 90,")));
  EXPECT_NEAR(h.start_heading, std::numbers::pi / 2, 1e-12);
  EXPECT_FALSE(test::loadScene(write(kValid)).fixedWing());  // holonomic by default
  EXPECT_DOUBLE_EQ(test::loadScene(write(kValid)).control_step, 0.05);
  // A scene that omits time.control_step never fails because of its default: with a turn radius
  // too tight for 0.05 s, the default is the largest step the guidance resolves.
  const Scene tight = test::loadScene(write(replaced(
      kValid, "speed: 2,", "speed: 2, model: fixed_wing, turn_radius: 0.1, min_speed: 1,")));
  const double most = kLookaheadShare * tight.planTurnRadius() / tight.speed / kLookaheadSteps;
  EXPECT_LT(most, 0.05);
  EXPECT_DOUBLE_EQ(tight.control_step, most);
}

TEST(Scene, MotionObstacleNeedsPositiveTimeOffset) {
  std::string text =
      replaced(kValid, "{family: sensor, instance: 3, position: [-3, 0.5], visible: 60}",
               "{family: motion, instance: 6, position: [0, -5000], visible: 60}");
  EXPECT_NE(errorOf(text).find("obstacles[0].time_offset: must be > 0"), std::string::npos)
      << errorOf(text);
}

}  // namespace
}  // namespace obspace::experiments

#include <obspace/collision/spacetime.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/scenarios/certify.hpp>

namespace obspace::experiments {
namespace {

scenarios::Certificate sceneCertificate(const std::string& family) {
  scenarios::Certificate c;
  c.identity = makeGenerator("gauss")->identity();
  c.samples = 60;
  c.family = family;
  c.family_moves = family != "sensor";
  c.alphas = {0.8, 0.9};
  c.scales = {{1.1, 1.25}};
  c.delta = 0.05;
  c.calibration_instances = 100;
  c.truth = 20000;
  c.seed = 1;
  c.version = "test";
  return c;
}

// An obstacle's `certificates` key scales that method's spaces by the certificate at the scene's
// alpha; a certificate for another family, method, sample count or alpha is refused on load.
TEST(Scene, CertificatesScaleTheirMethodsSpaces) {
  const std::string good = ::testing::TempDir() + "obspace_scene_cert_sensor.json";
  scenarios::saveCertificate(good, sceneCertificate("sensor"));
  const std::string text =
      replaced(kValid, "visible: 60}", "visible: 60, certificates: {gauss: " + good + "}}");
  const Scene s = test::loadScene(write(text));
  ASSERT_EQ(s.obstacles[0].certificates.count("gauss"), 1u);
  const std::vector<PlacedObstacle> placed = placeObstacles(s);
  const GeneratorSet set(builtinGenerators(), {"gauss", "ilp"}, placed);
  EXPECT_EQ(set.scale(0, 0, 0.9, 0.0), 1.25);
  EXPECT_EQ(set.scale(1, 0, 0.9, 0.0), 1.0);  // ilp has no certificate
  const std::vector<std::vector<PointMatrix>> visible = drawVisible(placed, {0.0}, 1);
  const MethodResult scaled = buildSpaces("gauss", set, 0, visible, {0.0}, 0.9);
  const double unscaled = makeGenerator("gauss")->generate(Samples(visible[0][0]), 0.9).area();
  EXPECT_NEAR(scaled.space_area_mean, unscaled * 1.25 * 1.25, 1e-9 * unscaled);

  const std::string other = ::testing::TempDir() + "obspace_scene_cert_motion.json";
  scenarios::saveCertificate(other, sceneCertificate("motion"));
  for (const auto& [cert, needle] : std::vector<std::pair<std::string, std::string>>{
           {other, "family motion"}, {"/nonexistent.json", "cannot open"}}) {
    try {
      test::loadScene(write(
          replaced(kValid, "visible: 60}", "visible: 60, certificates: {gauss: " + cert + "}}")));
      FAIL() << cert;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("obstacles[0].certificates.gauss"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(test::loadScene(write(replaced(kValid, "visible: 60}",
                                              "visible: 60, certificates: {ilp: " + good + "}}"))),
               InvalidInput);  // made for gauss
}

}  // namespace
}  // namespace obspace::experiments

namespace obspace::experiments {
namespace {

const std::string kLeaving = R"(name: leaving
alpha: 0.9
world: {x: [-3000, 3000], y: [-3000, 3000]}
ego: {start: [-2500, 0], goal: [2500, 0], speed: 100, separation: 20, acceleration: 10, goal_tolerance: 50}
time: {horizon: 100, slice: 5}
planner: {name: STRRTstar, iterations: 2000, repetitions: 1}
episodes: 2
obstacles:
  - {family: motion, instance: 6, position: [0, 1500], time_offset: 3, leaves: 12, visible: 60}
  - {family: sensor, instance: 3, position: [0, -1500], visible: 60}
)";

// An obstacle's `leaves` key: its spaces end at the first slice at or after it, its true tracks
// at the first track step at or after it, each marked with the time it is gone after.
TEST(Scene, AnObstacleThatLeavesHasSpacesAndTracksUpToItsLeaving) {
  const Scene s = test::loadScene(write(kLeaving));
  ASSERT_EQ(s.obstacles.size(), 2u);
  EXPECT_DOUBLE_EQ(s.obstacles[0].leaves, 12.0);
  EXPECT_TRUE(s.leaving());
  EXPECT_FALSE(s.obstacles[1].leavesEarly());
  EXPECT_EQ(slicesUntil({0, 5, 10, 15, 20}, 12.0), 4u);
  EXPECT_EQ(slicesUntil({0, 5, 10, 15, 20}, 10.0), 3u);
  EXPECT_EQ(slicesUntil({0, 5, 10}, std::numeric_limits<double>::infinity()), 3u);
  const std::vector<PlacedObstacle> placed = placeObstacles(s);
  const std::vector<double> times = s.sliceTimes();
  const auto visible = drawVisible(placed, times, 1);
  ASSERT_EQ(visible[0].size(), 4u);  // 0, 5, 10 and 15 s
  EXPECT_EQ(visible[1].size(), 1u);
  const GeneratorSet generators(builtinGenerators(), {"gauss"}, placed);
  const MethodResult row = buildSpaces("gauss", generators, 0, visible, times, s.alpha);
  EXPECT_EQ(row.spaces[0].times.back(), 15.0);
  EXPECT_EQ(row.spaces[0].until, 15.0);
  EXPECT_FALSE(std::isfinite(row.spaces[1].until));
  // The field holds it until 15 s, then not.
  const SpaceTimeField field(row.spaces, s.separation, s.speed, s.horizon);
  EXPECT_EQ(field.crossSections(10.0).size(), 2u);
  EXPECT_EQ(field.crossSections(20.0).size(), 1u);
  const auto tracks = realiseTruths(s, placed, 2, 1);
  const ObstacleTrack& tr = tracks[0][0];
  EXPECT_EQ(tr.until, 12.0);
  EXPECT_GE(tr.dt * static_cast<double>(tr.positions.size() - 1), 12.0);
  EXPECT_LT(tr.dt * static_cast<double>(tr.positions.size() - 2), 12.0);
  EXPECT_FALSE(tracks[0][1].leaves());
  // The whole plan runs: every flight's obstacle leaves as planned.
  PlanOptions opt;
  opt.methods = {"gauss"};
  const PlanReport report = runScene(s, opt);
  EXPECT_EQ(report.rows[0].runs, 1);
}

TEST(Scene, LeavesIsRefusedWhereItCannotHold) {
  const auto error = [](const std::string& from, const std::string& to) {
    return errorOf(replaced(kLeaving, from, to));
  };
  EXPECT_NE(error("position: [0, -1500], visible", "position: [0, -1500], leaves: 5, visible")
                .find("obstacles[1].leaves: applies to a moving family"),
            std::string::npos);
  EXPECT_NE(error("leaves: 12", "leaves: 100").find("obstacles[0].leaves: must be before"),
            std::string::npos);
  EXPECT_NE(error("leaves: 12", "leaves: 0").find("obstacles[0].leaves"), std::string::npos);
  EXPECT_NE(error("episodes: 2", "episodes: 2\nsensor: {range: 1000}")
                .find("closed loop does not model obstacles that leave"),
            std::string::npos);
  EXPECT_NE(error("episodes: 2", "episodes: 2\nrisk: 0.1")
                .find("a risk budget does not model obstacles that leave"),
            std::string::npos);
  // plan --risk on a scene that has none is refused by runScene.
  Scene s = test::loadScene(write(kLeaving));
  s.risk = 0.1;
  PlanOptions opt;
  opt.methods = {"gauss"};
  EXPECT_THROW(runScene(s, opt), InvalidInput);
}

}  // namespace
}  // namespace obspace::experiments
