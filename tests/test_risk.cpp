// Risk budgets (risk.hpp, track_certificate.hpp): the tube gauge against a brute-force Minkowski
// blend, track scores, the conformal rank, measured track coverage on fresh instances, and the
// allocation with a stand-in planner.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <obspace/experiments/risk.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/experiments/track_certificate.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "scene_runtime.hpp"
#include "test_util.hpp"

namespace obspace::experiments {
namespace {

ConvexPolygon box(double x, double y, double w, double h) {
  return ConvexPolygon({{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}});
}

// The blend (1 - f) (c_a + s (a - c_a)) + f (c_b + s (b - c_b)) as the hull of vertex sums.
ConvexPolygon blend(const ConvexPolygon& a, const ConvexPolygon& b, double f, double s) {
  std::vector<Point2> sums;
  const ConvexPolygon as = a.scaled(s), bs = b.scaled(s);  // kept alive for the loops
  for (const Point2& u : as.vertices())
    for (const Point2& v : bs.vertices())
      sums.push_back((1.0 - f) * u + f * v);
  return ConvexPolygon::convexHull(sums);
}

TEST(Risk, TubeGaugeIsTheMinkowskiBlendsGauge) {
  const ConvexPolygon a = box(0.0, 0.0, 4.0, 2.0);
  const ConvexPolygon b({{10.0, 5.0}, {13.0, 4.0}, {14.0, 8.0}, {11.0, 9.0}, {9.5, 7.0}});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 20.0);
  for (int k = 0; k < 300; ++k) {
    const double f = (k % 11) / 10.0;
    const Point2 p(u(rng), u(rng));
    const double g = tubeGauge(a, b, f, p);
    ASSERT_TRUE(std::isfinite(g));
    // p lies on the boundary of the blend scaled by its gauge: inside just above, outside below.
    if (g < 1e-3)
      continue;
    EXPECT_TRUE(blend(a, b, f, g * (1.0 + 1e-9)).contains(p)) << k;
    EXPECT_FALSE(blend(a, b, f, g * (1.0 - 1e-6)).contains(p)) << k;
  }
  // The ends are the polygons' own gauges about their centroids.
  const Point2 q(5.0, 3.0);
  EXPECT_NEAR(tubeGauge(a, b, 0.0, q), ObstacleSpace(a).gauge(q), 1e-12);
  EXPECT_NEAR(tubeGauge(a, b, 1.0, q), ObstacleSpace(b).gauge(q), 1e-12);
}

TEST(Risk, TrackScoreIsTheScaleThatHoldsTheWholeTrack) {
  MovingObstacle mo;
  mo.times = {0.0, 5.0, 10.0};
  mo.spaces = {box(0.0, -1.0, 2.0, 2.0), box(10.0, -1.0, 2.0, 2.0), box(20.0, -2.0, 4.0, 4.0)};
  std::vector<double> t;
  std::vector<Point2> p;
  for (int j = 0; j <= 20; ++j) {  // a track that bulges off the tube's axis between slices
    t.push_back(0.5 * j);
    p.emplace_back(2.2 * t.back() + 1.0, 1.5 * std::sin(0.6 * t.back()));
  }
  const double s = trackScore(mo, t, p);
  EXPECT_GT(s, 1.0);
  auto worst = [&](double scale) {  // the largest gauge of the scaled tube over the track
    MovingObstacle sc;
    sc.times = mo.times;
    for (const ObstacleSpace& x : mo.spaces)
      sc.spaces.push_back(x.scaled(scale));
    return trackScore(sc, t, p);
  };
  EXPECT_NEAR(worst(s), 1.0, 1e-9);  // scaled by its score, the tube just holds the track
  EXPECT_GT(worst(0.99 * s), 1.0);
  // Samples outside the slices' time span do not count; a static obstacle scores one position.
  t.push_back(30.0);
  p.emplace_back(500.0, 500.0);
  EXPECT_NEAR(trackScore(mo, t, p), s, 1e-12);
  MovingObstacle fixed;
  fixed.spaces = {box(0.0, 0.0, 2.0, 2.0)};
  fixed.times = {0.0};
  EXPECT_NEAR(trackScore(fixed, {0.0}, {Point2(3.0, 1.0)}), 2.0, 1e-12);
}

TrackCertificate ranks(int K) {
  TrackCertificate c;
  for (int k = 1; k <= K; ++k)
    c.scores.push_back(k);
  return c;
}

TEST(Risk, TrackLevelsUseTheSplitConformalRank) {
  const TrackCertificate c = ranks(99);
  EXPECT_DOUBLE_EQ(c.scaleAt(0.9), 90.0);  // ceil(100 * 0.9)
  EXPECT_DOUBLE_EQ(c.scaleAt(0.95), 95.0);
  EXPECT_DOUBLE_EQ(c.scaleAt(0.99), 99.0);
  EXPECT_DOUBLE_EQ(c.maxLevel(), 0.99);
  try {
    c.scaleAt(0.999);
    FAIL() << "0.999 needs 999 instances";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("needs at least 999 calibration instances"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(c.scaleAt(1.0), InvalidInput);
  EXPECT_THROW(c.scaleAt(0.0), InvalidInput);
  EXPECT_DOUBLE_EQ(ranks(999).scaleAt(0.999), 999.0);
}

// P(X <= h) for X ~ BetaBinomial(n, a, b): the number of n fresh scores at or below a
// split-conformal quantile of rank k among K (a = k, b = K + 1 - k) when the guarantee holds
// exactly (the calibration's own share held is Beta(a, b)).
double betaBinomialCdf(int h, int n, double a, double b) {
  auto lbeta = [](double x, double y) {
    return std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y);
  };
  double p = 0.0;
  for (int j = 0; j <= h; ++j) {
    const double lchoose = std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0);
    p += std::exp(lchoose + lbeta(j + a, n - j + b) - lbeta(a, b));
  }
  return p;
}

// The guarantee, measured: fresh instances' scores (a second calibration run under another seed
// draws exactly those) fall at or below the certified scale as often as the level promises: the
// count held is not below the 0.1% quantile of its distribution under the guarantee (a
// certificate that covers less, e.g. one calibrated on other spaces than the scene's, fails).
void expectCoverage(const std::string& family, int K, int fresh, double level,
                    const TrackSchedule& schedule) {
  TrackCertifyConfig c;
  c.family = family;
  c.methods = {"bb", "gauss"};
  c.calibration_instances = K;
  c.schedule = schedule;
  c.threads = 2;
  const std::vector<TrackCertificate> certs = certifyTracks(c);
  c.seed = 2;
  c.calibration_instances = fresh;
  const std::vector<TrackCertificate> test = certifyTracks(c);
  const double k = std::ceil((K + 1) * level - 1e-9);
  for (std::size_t m = 0; m < certs.size(); ++m) {
    const double scale = certs[m].scaleAt(level);
    int held = 0;
    for (double s : test[m].scores)
      held += s <= scale;
    EXPECT_GT(betaBinomialCdf(held, fresh, k, K + 1 - k), 1e-3)
        << family << " " << c.methods[m] << ": " << held << "/" << fresh << " tracks held";
    // The level buys coverage: at a far lower one, fewer tracks stay in.
    int low = 0;
    for (double s : test[m].scores)
      low += s <= certs[m].scaleAt(0.3);
    EXPECT_LT(low, held) << family << " " << c.methods[m];
  }
}

TEST(Risk, TrackCertificatesHoldOnFreshMotionAndSensorObstacles) {
  // Under the sanitizers on fewer instances (a motion instance flies Box2D flights at -O1).
  const int K = test::kSanitized ? 99 : 199, fresh = test::kSanitized ? 100 : 300;
  expectCoverage("motion", K, fresh, 0.9, {5.0, 60.0, 3.0, 3.0});
  expectCoverage("sensor", K, fresh, 0.9, {});
}

TEST(Risk, TrackCertificatesHoldOnFreshBehaviorObstacles) {
  if (test::kSanitized)  // 99 behavior instances, each fitting its GMM: 45-65 s each at -O1
    GTEST_SKIP() << "behavior track coverage runs in the release build";
  expectCoverage("behavior", 39, 60, 0.8, {5.0, 60.0, 0.0, 10.0});
}

TEST(Risk, TrackCertificatesRefuseBadConfigurations) {
  TrackCertifyConfig c;
  c.family = "sensor";
  c.schedule = {5.0, 60.0, 0.0, 0.0};
  EXPECT_THROW(certifyTracks(c), InvalidInput);  // a schedule on a static family
  c.family = "motion";
  c.schedule = {};
  EXPECT_THROW(certifyTracks(c), InvalidInput);  // no schedule on a moving one
  c.schedule = {5.0, 60.0, 3.0, 3.0};
  c.calibration_instances = 10;
  EXPECT_THROW(certifyTracks(c), InvalidInput);
  c.calibration_instances = 19;
  c.methods = {"nope"};
  EXPECT_THROW(certifyTracks(c), InvalidInput);
}

TEST(Risk, TrackCertificatesRoundTripAndRefuseCorruptFiles) {
  TrackCertifyConfig c;
  c.family = "motion";
  c.methods = {"gauss"};
  c.calibration_instances = 19;
  c.schedule = {5.0, 30.0, 3.0, 3.0};
  const TrackCertificate t = certifyTracks(c).front();
  const auto dir = std::filesystem::temp_directory_path() / "obspace_test_risk";
  std::filesystem::create_directories(dir);
  const auto path = dir / "gauss_motion.track.json";
  saveTrackCertificate(path, t);
  const TrackCertificate r = loadTrackCertificate(path);
  EXPECT_EQ(r.scores, t.scores);
  EXPECT_EQ(r.identity.text(), t.identity.text());
  EXPECT_DOUBLE_EQ(r.schedule.slice, 5.0);
  EXPECT_EQ(r.scheduleMismatch(3.0, 5.0, 30.0), "");
  EXPECT_NE(r.scheduleMismatch(3.0, 2.5, 30.0), "");
  EXPECT_NE(r.scheduleMismatch(7.0, 5.0, 30.0), "");
  const auto bad = dir / "bad.track.json";
  for (const std::string& text :
       {std::string("{"), std::string("{\"kind\": \"obspace certificate\"}"),
        trackCertificateJson(t).replace(trackCertificateJson(t).find("\"scores\""), 8,
                                        "\"scorez\"")}) {
    std::ofstream(bad) << text;
    EXPECT_THROW(loadTrackCertificate(bad), InvalidInput) << text.substr(0, 40);
  }
  EXPECT_THROW(loadTrackCertificate(dir / "missing.track.json"), InvalidInput);
  std::filesystem::remove_all(dir);
}

// Two static obstacles 1 km and 20 m above the x axis (separation 10 m), and a certificate
// whose scale runs from 1 to 2 over the levels.
struct TwoObstacles {
  Scene scene;
  std::vector<MovingObstacle> base = {{{0.0}, {box(0.0, 1000.0, 20.0, 20.0)}},
                                      {{0.0}, {box(0.0, 20.0, 20.0, 20.0)}}};
  TrackCertificate cert = ranks(999);
  TwoObstacles() {
    scene.separation = 10.0;
    scene.speed = 10.0;
    for (double& s : cert.scores)
      s = 1.0 + s / 999.0;
  }
};

// The lowest y of the second obstacle's (only) part.
double bottomOf(const std::vector<MovingObstacle>& spaces) {
  double bottom = 1e300;
  for (const Point2& v : spaces[1].spaces.front().parts().front().vertices())
    bottom = std::min(bottom, v.y());
  return bottom;
}

// The stand-in planner's path passes 1 km from the first obstacle and skims the
// second, so allocation lifts the first to the top of the ladder and gives the second its risk.
TEST(Risk, AllocationLiftsFarObstaclesAndFeedsTheOnesThatBind) {
  const TwoObstacles t;
  const Scene& scene = t.scene;
  const std::vector<MovingObstacle>& base = t.base;
  const TrackCertificate& cert = t.cert;
  const std::vector<const TrackCertificate*> certs = {&cert, &cert};
  int calls = 0;
  const PlanFn plan = [&](const std::vector<MovingObstacle>& spaces, std::uint64_t) {
    ++calls;
    // A straight path that passes just under the second obstacle's space (clear by 1 um): the
    // smaller the space, the nearer its line and the earlier its arrival.
    const double y = bottomOf(spaces) - scene.separation - 1e-6;
    return std::optional<std::vector<Waypoint>>(
        std::vector<Waypoint>{{Point2(-100.0, y), 0.0}, {Point2(100.0, y), 100.0 - y}});
  };
  const RiskAllocation a = allocateRisk(scene, base, certs, 0.02, defaultRiskLadder(), 4, 1, plan);
  ASSERT_EQ(a.levels.size(), 2u);
  EXPECT_DOUBLE_EQ(a.levels[0], 0.999);  // far: the top level
  EXPECT_LT(a.levels[1], 0.99);          // binding: the budget the far one freed
  EXPECT_NEAR(a.spent, 0.02, 1e-12);
  EXPECT_GE(a.rounds, 2);
  EXPECT_EQ(a.rounds, calls);
  ASSERT_FALSE(a.arrivals.empty());
  for (std::size_t k = 1; k < a.arrivals.size(); ++k)
    EXPECT_LE(a.arrivals[k], a.arrivals[k - 1]);  // the best plan never gets worse
  const RiskAllocation again =
      allocateRisk(scene, base, certs, 0.02, defaultRiskLadder(), 4, 1, plan);
  EXPECT_EQ(again.levels, a.levels);
  // No plan at all: uniform levels, one attempt.
  const RiskAllocation none = allocateRisk(scene, base, certs, 0.02, defaultRiskLadder(), 4, 1,
                                           [](const std::vector<MovingObstacle>&, std::uint64_t) {
                                             return std::optional<std::vector<Waypoint>>();
                                           });
  EXPECT_EQ(none.levels, uniformLevels(2, 0.02));
  EXPECT_EQ(none.rounds, 2);  // uniform, then the lowest level
  EXPECT_TRUE(none.arrivals.empty());
}

}  // namespace
}  // namespace obspace::experiments

namespace obspace::experiments {
namespace {

std::string riskScene(const std::string& risk) {
  return "name: r\nalpha: 0.9\nworld: {x: [-1000, 1000], y: [-1000, 1000]}\n"
         "ego: {start: [-900, 0], goal: [900, 0], speed: 40, separation: 40, acceleration: 10, "
         "goal_tolerance: 25}\ntime: {horizon: 70, slice: 5}\n"
         "planner: {name: RRT, iterations: 1000, repetitions: 1}\nepisodes: 1\n"
         "obstacles:\n  - {family: sensor, instance: 6, position: [0, 500], visible: 50}\n" +
         risk;
}

TEST(Risk, SceneKeysAreParsedAndChecked) {
  EXPECT_DOUBLE_EQ(test::parseScene(riskScene(""), "s").risk, 0.0);
  EXPECT_DOUBLE_EQ(test::parseScene(riskScene("risk: 0.02\n"), "s").risk, 0.02);
  const Scene m =
      test::parseScene(riskScene("risk: {budget: 0.05, ladder: [0.9, 0.99], rounds: 2}\n"), "s");
  EXPECT_DOUBLE_EQ(m.risk, 0.05);
  EXPECT_EQ(m.risk_ladder, (std::vector<double>{0.9, 0.99}));
  EXPECT_EQ(m.risk_rounds, 2);
  // Track certificates by scene key, relative to nothing here (absolute paths): the shipped bb
  // one for sensor obstacles at 100 samples attaches; one of another family is refused.
  const std::string dir = std::string(OBSPACE_SOURCE_DIR) + "/scenarios/certificates/track/";
  std::string hundred =
      riskScene("risk: {budget: 0.05, certificates: [" + dir + "bb_sensor.track.json]}\n");
  hundred.replace(hundred.find("visible: 50"), 11, "visible: 100");
  const Scene attached = test::parseScene(hundred, "s");
  EXPECT_EQ(attached.obstacles.front().track_certificates.count("bb"), 1u);
  std::string other =
      riskScene("risk: {budget: 0.05, certificates: [" + dir + "bb_motion.track.json]}\n");
  other.replace(other.find("visible: 50"), 11, "visible: 100");
  EXPECT_THROW(test::parseScene(other, "s"), InvalidInput);
  EXPECT_THROW(test::parseScene(riskScene("risk: {budget: 0.05, certificates: [" + dir +
                                          "bb_sensor.track.json]}\n"),
                                "s"),
               InvalidInput);  // 50 visible samples, certified for 100
  for (const char* bad :
       {"risk: 1.5\n", "risk: 0\n", "risk: {budget: 0.05, ladder: [0.99, 0.9]}\n",
        "risk: {budget: 0.05, ladder: [1.2]}\n", "risk: {budget: 0.05, nope: 1}\n",
        "risk: {budget: 0.05, certificates: [missing.track.json]}\n", "risk: {ladder: [0.9]}\n"}) {
    EXPECT_THROW(test::parseScene(riskScene(bad), "s"), InvalidInput) << bad;
  }
}

}  // namespace
}  // namespace obspace::experiments

namespace obspace::experiments {
namespace {

// Uniform levels block the stand-in planner; at the ladder's lowest level it finds a path that
// clears the far obstacle at the top and the near one at 0.98: within a budget of 0.05, not 0.01.
TEST(Risk, AllocationFallsBackToTheLevelsARelaxedPlanClears) {
  const TwoObstacles t;
  const Scene& scene = t.scene;
  const std::vector<MovingObstacle>& base = t.base;
  const TrackCertificate& cert = t.cert;
  const std::vector<const TrackCertificate*> certs = {&cert, &cert};
  // Solves only when the near obstacle's scale is below 1.95 (level < 0.95), along y = 0: the
  // near space's bottom at scale s is 30 - 10 s, clear of the line by 10 m up to s < 2.
  const PlanFn plan = [&](const std::vector<MovingObstacle>& spaces, std::uint64_t) {
    if (bottomOf(spaces) < 30.0 - 10.0 * 1.95)
      return std::optional<std::vector<Waypoint>>();
    return std::optional<std::vector<Waypoint>>(
        std::vector<Waypoint>{{Point2(-100.0, 0.0), 0.0}, {Point2(100.0, 0.0), 20.0}});
  };
  const RiskAllocation a = allocateRisk(scene, base, certs, 0.05, defaultRiskLadder(), 2, 1, plan);
  EXPECT_EQ(a.levels, (std::vector<double>{0.999, 0.998}));  // the line clears both up to s < 2
  EXPECT_EQ(a.rounds, 2);
  ASSERT_EQ(a.arrivals.size(), 1u);
  EXPECT_LE(a.spent, 0.05);
  // With rounds to spare, the budget left goes to the near obstacle, which stopped below the
  // top: its level falls, the whole budget is spent and the best plan is kept.
  const RiskAllocation more =
      allocateRisk(scene, base, certs, 0.05, defaultRiskLadder(), 4, 1, plan);
  EXPECT_DOUBLE_EQ(more.levels[0], 0.999);
  EXPECT_NEAR(more.levels[1], 0.998 - 0.047, 1e-12);
  EXPECT_NEAR(more.spent, 0.05, 1e-12);
  EXPECT_EQ(more.arrivals.front(), more.arrivals.back());
  TrackCertificate steep = cert;  // scales grow fast: the near obstacle clears 0.95 at most
  for (std::size_t k = 0; k < steep.scores.size(); ++k)
    steep.scores[k] = 1.0 + 1.2 * std::pow(static_cast<double>(k) / 999.0, 8.0);
  const std::vector<const TrackCertificate*> tight = {&cert, &steep};
  const RiskAllocation b = allocateRisk(scene, base, tight, 0.01, defaultRiskLadder(), 2, 1, plan);
  EXPECT_EQ(b.levels, uniformLevels(2, 0.01));  // 0.95 and 0.999 spend 0.051 > 0.01: no plan
  EXPECT_TRUE(b.arrivals.empty());
}

}  // namespace
}  // namespace obspace::experiments
