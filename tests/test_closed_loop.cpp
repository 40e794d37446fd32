// Closed loop (closed_loop.hpp): the predictor against the truth it observes, the cut of an
// open-loop obstacle at a replan time against the field's own cross-section, the scene keys, and
// closed-loop flights that replan, stay on their plans and repeat for a seed on any thread count.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <obspace/collision/spacetime.hpp>
#include <obspace/experiments/closed_loop.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "scene_runtime.hpp"
#include "test_util.hpp"

namespace obspace::experiments {
namespace {

// motion_crossing (holonomic or fixed-wing) with a small budget: one run, 3 flights.
std::string crossing(const std::string& model, const std::string& extra) {
  return test::crossingScene(model, extra);
}

Scene loaded(const std::string& text) {
  Scene s = test::parseScene(text, "cl.yaml");
  buildSceneObstacles(s);
  return s;
}

double spread(const PointMatrix& m) {
  const Eigen::RowVector2d mean = m.colwise().mean();
  return std::sqrt((m.rowwise() - mean).rowwise().squaredNorm().mean());
}

TEST(ClosedLoop, PredictionsFromObservationsCloseInOnTheTruth) {
  const Scene scene = loaded(crossing("holonomic", "sensor: {}\n"));
  const std::vector<PlacedObstacle> placed = placeObstacles(scene);
  const PlacedObstacle& o = placed.front();
  const TrackPool pool(o, 1000, 0.5, 60.0, 11);
  // One true flight of the obstacle (not in the pool), observed every second from 5 s to 15 s.
  scenarios::Rng truth_rng(99);
  std::vector<double> times;
  for (int t = 0; t <= 40; ++t)
    times.push_back(o.spec.time_offset + t);
  std::vector<Point2> truth;
  for (const PointMatrix& m : o.instance->realise(times, 1, truth_rng))
    truth.emplace_back(o.toWorld(m).row(0).transpose());
  scenarios::Rng noise_rng(5);
  std::normal_distribution<double> noise(0.0, 5.0);
  std::vector<Observation> seen;
  for (int t = 5; t <= 15; ++t) {
    const double dx = noise(noise_rng);
    seen.push_back({static_cast<double>(t), truth[t] + Point2(dx, noise(noise_rng))});
  }
  const std::vector<double> at{15.0, 25.0, 40.0};
  scenarios::Rng rng(3), rng_again(3), prior_rng(3);
  const Prediction p = predictObstacle(pool, seen, at, 200, 5.0, 10.0, rng);
  const Prediction prior = predictObstacle(pool, {}, at, 200, 5.0, 10.0, prior_rng);
  ASSERT_EQ(p.samples.size(), at.size());
  EXPECT_GE(p.effective_size, 100.0);  // the kernel keeps n flights' worth of weight
  EXPECT_GT(p.kernel, 0.0);
  for (std::size_t i = 0; i < at.size(); ++i) {
    const Point2 mean = p.samples[i].colwise().mean().transpose();
    const double error = (mean - truth[static_cast<std::size_t>(at[i])]).norm();
    SCOPED_TRACE("at " + std::to_string(at[i]) + " s: error " + std::to_string(error) +
                 " m, spread " + std::to_string(spread(p.samples[i])) + " m, prior spread " +
                 std::to_string(spread(prior.samples[i])) + " m");
    // Near the last observation the prediction is a few metres wide, far below the prior's; it
    // widens with the lead time and stays about the truth.
    EXPECT_LT(spread(p.samples[i]), 0.5 * spread(prior.samples[i]));
    EXPECT_LT(error, 3.0 * spread(p.samples[i]) + 10.0);
  }
  EXPECT_LT(spread(p.samples[0]), 15.0);
  EXPECT_LT(spread(p.samples[0]), spread(p.samples[2]));
  // The same draws for the same generator state.
  const Prediction again = predictObstacle(pool, seen, at, 200, 5.0, 10.0, rng_again);
  EXPECT_EQ(again.samples[2], p.samples[2]);
  EXPECT_THROW(predictObstacle(pool, seen, at, 0, 5.0, 10.0, rng), InvalidInput);
}

TEST(ClosedLoop, CutAtIsTheFieldsCrossSectionThenItsSlices) {
  MovingObstacle o;
  o.times = {0.0, 2.0, 4.0, 6.0};
  for (int k = 0; k < 4; ++k) {
    const double x = 10.0 * k, w = 2.0 + k;
    o.spaces.emplace_back(ConvexPolygon({{x, 0.0}, {x + w, 0.0}, {x + w, w}, {x, w}}));
  }
  const SpaceTimeField field({o}, 1.0, 1.0, 6.0);
  const MovingObstacle cut = cutAt(o, 3.3);
  ASSERT_EQ(cut.times, (std::vector<double>{0.0, 4.0 - 3.3, 6.0 - 3.3}));
  EXPECT_NEAR(cut.spaces[0].area(), field.crossSections(3.3)[0].area(), 1e-9);
  EXPECT_EQ(cut.spaces[1].parts()[0].vertices(), o.spaces[2].parts()[0].vertices());
  // A static obstacle is itself; past the last slice the last one holds.
  MovingObstacle still;
  still.times = {0.0};
  still.spaces.push_back(o.spaces[0]);
  EXPECT_EQ(cutAt(still, 3.0).spaces.size(), 1u);
  const MovingObstacle late = cutAt(o, 7.0);
  EXPECT_EQ(late.times.front(), 0.0);
  EXPECT_NEAR(late.spaces.front().area(), o.spaces.back().area(), 1e-9);
}

TEST(ClosedLoop, SceneKeysAreCheckedAtLoad) {
  const Scene s =
      test::parseScene(crossing("holonomic",
                                "sensor: {range: 800, rate: 2, noise: 3}\n"
                                "replan: {period: 4, iterations: 1000, particles: 200}\n"),
                       "cl.yaml");
  ASSERT_TRUE(s.closedLoop());
  EXPECT_EQ(s.sensor->range, 800.0);
  EXPECT_EQ(s.sensor->rate, 2.0);
  EXPECT_EQ(s.sensor->noise, 3.0);
  EXPECT_EQ(s.replan.period, 4.0);
  EXPECT_EQ(s.replan.iterations, 1000u);
  EXPECT_EQ(s.replan.particles, 200);
  EXPECT_FALSE(test::parseScene(crossing("holonomic", ""), "cl.yaml").closedLoop());
  auto refused = [](const std::string& text, const std::string& what) {
    try {
      test::parseScene(text, "cl.yaml");
      ADD_FAILURE() << "accepted; expected: " << what;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused(crossing("holonomic", "replan: {period: 4}\n"), "replan: applies to a closed-loop");
  refused(crossing("holonomic", "sensor: {rate: 0}\n"), "sensor.rate");
  refused(crossing("holonomic", "sensor: {noise: -1}\n"), "sensor.noise");
  refused(crossing("holonomic", "sensor: {ranges: 5}\n"), "sensor.ranges: unknown key");
  refused(crossing("holonomic", "sensor: {}\nreplan: {particles: 5}\n"), "replan.particles");
  const std::string still =
      "name: s\nalpha: 0.9\nworld: {x: [0, 100], y: [0, 100]}\n"
      "ego: {start: [5, 5], goal: [95, 95], speed: 5, separation: 1, acceleration: 2, "
      "goal_tolerance: 2}\ntime: {horizon: 60, slice: 60}\n"
      "planner: {name: RRTConnect, iterations: 100, repetitions: 1}\nepisodes: 1\nsensor: {}\n"
      "obstacles:\n  - {family: sensor, instance: 1, position: [50, 50], visible: 100}\n";
  refused(still, "no moving obstacle");
}

// One method's row and its closed-loop row (with its first flight recorded).
std::pair<MethodResult, MethodResult> rows(const Scene& scene, int threads) {
  PlanOptions opt;
  opt.methods = {"gauss"};
  opt.threads = threads;
  opt.flown_tracks = true;
  const PlanReport r = runScene(scene, opt);
  EXPECT_EQ(r.rows.size(), 2u);
  return {r.rows.at(0), r.rows.at(1)};
}

void expectClosedLoopFlights(const Scene& scene) {
  const auto [open, cl] = rows(scene, 2);
  ASSERT_EQ(open.solved, 1) << "the open-loop plan the flights start from";
  EXPECT_EQ(cl.method, "gauss+cl");
  EXPECT_EQ(cl.flights, 3u);
  EXPECT_TRUE(cl.closed_loop && open.closed_loop);
  EXPECT_GT(cl.replans_mean, 12.0);  // a replan every 2 s of a flight of about 50 s
  EXPECT_GT(cl.adopted_mean, 0.0);   // and some were flown
  EXPECT_GT(cl.coverage_checked, 0u);
  EXPECT_GT(cl.coverage, 0.5);
  // Every new plan goes on from the old one: the ego follows the plans in force as it follows
  // an open-loop plan.
  EXPECT_EQ(cl.untracked, 0u) << "largest tracking error " << cl.max_tracking_error << " m";
  EXPECT_GT(cl.flown_arrival_mean, 0.0);
  EXPECT_GT(open.flown_arrival_mean, 0.0);
  // The recorded flight: a tick a second, every adopted plan going on from the plan before it
  // at its tick, and the last one the row's plan.
  ASSERT_FALSE(cl.closed_record.empty());
  EXPECT_NEAR(cl.closed_record[1].t, 1.0, 1e-6);
  std::vector<Waypoint> before = open.paths.front();
  int adopted = 0;
  for (const ClosedLoopTick& tick : cl.closed_record) {
    if (tick.adopted.empty())
      continue;
    ++adopted;
    EXPECT_LT((planPosition(tick.adopted, tick.t) - planPosition(before, tick.t)).norm(), 1e-6)
        << "a jump at " << tick.t << " s";
    before = tick.adopted;
  }
  EXPECT_GT(adopted, 0);
  ASSERT_EQ(cl.paths.size(), 1u);
  EXPECT_EQ(cl.paths.front().back().t, before.back().t);
  // The same flights on one thread.
  const auto [open1, cl1] = rows(scene, 1);
  EXPECT_EQ(cl1.replans_mean, cl.replans_mean);
  EXPECT_EQ(cl1.adopted_mean, cl.adopted_mean);
  EXPECT_EQ(cl1.flown_arrival_mean, cl.flown_arrival_mean);
  EXPECT_EQ(cl1.losses, cl.losses);
  EXPECT_EQ(cl1.min_distance, cl.min_distance);
  EXPECT_EQ(cl1.coverage, cl.coverage);
}

TEST(ClosedLoop, HolonomicFlightsReplanOnTheirPlansAndRepeat) {
  expectClosedLoopFlights(loaded(crossing("holonomic", "sensor: {}\n")));
}

TEST(ClosedLoop, FixedWingFlightsReplanOnTheirPlansAndRepeat) {
  expectClosedLoopFlights(loaded(crossing("fixed_wing", "sensor: {}\n")));
}

}  // namespace
}  // namespace obspace::experiments
