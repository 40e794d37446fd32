#include <gtest/gtest.h>

#include <cstring>
#include <numbers>

#include <nlohmann/json.hpp>

#include <obspace/scenarios/evaluation.hpp>
#include <obspace/scenarios/family.hpp>
#include <obspace/scenarios/gmm.hpp>

#include "learned_runtime.hpp"
#include "test_util.hpp"

namespace obspace::scenarios {
namespace {

// FNV-1a over the bytes of the samples, as Box2D's determinism test hashes its replay.
std::uint64_t hashOf(const PointMatrix& p) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const auto* bytes = reinterpret_cast<const unsigned char*>(p.data());
  for (std::size_t k = 0; k < sizeof(double) * static_cast<std::size_t>(p.size()); ++k) {
    h = (h ^ bytes[k]) * 0x100000001b3ULL;
  }
  return h;
}

PointMatrix draw(const InstancePtr& instance, std::uint64_t seed, int n) {
  Rng rng(seed);
  return instance->sample(n, rng);
}

TEST(Families, SameSeedSameSamplesGoldenHash) {
  // Golden hashes of 500 samples per family (instance 7, draw seed 11) on this toolchain. A change
  // here means sampling changed: every recorded result in docs/ must then be re-measured.
  const std::pair<const char*, std::uint64_t> golden[] = {{"motion", 0x4b0c543eb08149e2ULL},
                                                          {"behavior", 0xd10b20d6e55a859aULL},
                                                          {"sensor", 0xdc791c588ecb5f0dULL}};
  // Each instance is built once (a behavior instance fits its GMM: 3 s here, about 50 s under
  // the sanitizers); the golden hash itself shows that building one is reproducible.
  for (const auto& [family, hash] : golden) {
    const FamilyPtr f = makeFamily(family);
    const InstancePtr seven = f->instance(7);
    const PointMatrix a = draw(seven, 11, 500), b = draw(seven, 11, 500);
    EXPECT_EQ(hashOf(a), hashOf(b)) << family;
    EXPECT_NE(hashOf(a), hashOf(draw(seven, 12, 500))) << family;
    EXPECT_NE(hashOf(a), hashOf(draw(f->instance(8), 11, 500))) << family;
    EXPECT_EQ(hashOf(a), hash) << family << std::hex << " hash 0x" << hashOf(a);
    EXPECT_TRUE(a.allFinite());
  }
}

TEST(Families, InstancesDifferInGeometry) {
  for (const std::string& name : familyNames()) {
    const FamilyPtr f = makeFamily(name);
    EXPECT_EQ(f->name(), name);
    const std::string one = f->instance(1)->describe();
    EXPECT_NE(one, f->instance(2)->describe()) << name;
    EXPECT_EQ(one, f->instance(1)->describe()) << name;  // built again, the same
  }
  EXPECT_THROW(makeFamily("weather"), InvalidInput);
}

// The flights end near the end of the planned path: Box2D integrates the Dubins steering.
TEST(Families, MotionFlightsFollowThePlan) {
  const InstancePtr inst = makeFamily("motion")->instance(3);
  Rng rng(5);
  const PointMatrix p = inst->sample(20000, rng);
  const auto params = nlohmann::json::parse(inst->describe());
  const Point2 end = inst->sketch().paths.front().back();
  const double flown = params["speed_mps"].get<double>() * params["horizon_s"].get<double>();
  const Point2 mean = p.colwise().mean().transpose();
  EXPECT_LT((mean - end).norm(), 0.05 * flown);
  // Speed spread: the along-path spread is about speed_sd * horizon (truncated at 2 sd).
  const double spread = std::sqrt(Samples(p).covariance().trace());
  EXPECT_GT(spread, params["speed_sd_mps"].get<double>() * params["horizon_s"].get<double>() * 0.5);
  EXPECT_LT(spread, 0.3 * flown);
}

// Every measurement is a ray hit on one of the circles plus N(0, s^2 I) noise, so its distance
// to the nearest circle boundary is about |N(0, s^2)|: mean s sqrt(2/pi).
TEST(Families, SensorHitsLieOnTheCircles) {
  const InstancePtr inst = makeFamily("sensor")->instance(4);
  Rng rng(6);
  const PointMatrix p = inst->sample(20000, rng);
  const double sd = nlohmann::json::parse(inst->describe())["noise_sd_m"].get<double>();
  const auto circles = inst->sketch().circles;
  ASSERT_EQ(circles.size(), 2u);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    double best = 1e300;
    for (const auto& [c, r] : circles) {
      best = std::min(best, std::abs((p.row(i).transpose() - c).norm() - r));
    }
    sum += best;
  }
  EXPECT_NEAR(sum / p.rows(), sd * std::sqrt(2.0 / std::numbers::pi), 0.25 * sd);
}

// Behavior samples follow the SIDs: nearly all lie within a few cross-track sd of a route.
TEST(Families, BehaviorSamplesFollowTheRoutes) {
  const InstancePtr inst = makeFamily("behavior")->instance(5);
  Rng rng(7);
  const PointMatrix p = inst->sample(5000, rng);
  const auto params = nlohmann::json::parse(inst->describe());
  const double lateral = params["lateral_sd_m"].get<double>();
  int near = 0;
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    double best = 1e300;
    for (const auto& path : inst->sketch().paths) {
      for (std::size_t k = 0; k + 1 < path.size(); ++k) {
        const Point2 a = path[k], b = path[k + 1], q = p.row(i).transpose();
        const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        best = std::min(best, (a + t * (b - a) - q).norm());
      }
    }
    near += best < 4.0 * lateral;
  }
  EXPECT_GT(near, 0.95 * p.rows());
}

// EM recovers a known two-component mixture.
TEST(Gmm, EmRecoversKnownMixture) {
  Rng rng(3);
  const Eigen::Index n = 6000;
  Eigen::MatrixXd data(n, 2);
  Eigen::Matrix2d c1, c2;
  c1 << 4.0, 1.2, 1.2, 1.0;
  c2 << 1.0, -0.5, -0.5, 2.0;
  const PointMatrix a = test::gaussian(n, Point2(-5, 0), c1, 1);
  const PointMatrix b = test::gaussian(n, Point2(6, 3), c2, 2);
  std::bernoulli_distribution first(0.3);
  for (Eigen::Index i = 0; i < n; ++i)
    data.row(i) = first(rng) ? a.row(i) : b.row(i);
  EmOptions o;
  o.components = 2;
  const GaussianMixture g = fitGmm(data, o);
  const std::size_t j = g.means[0](0) < g.means[1](0) ? 0 : 1;
  EXPECT_NEAR(g.weights[j], 0.3, 0.02);
  EXPECT_LT((g.means[j] - Eigen::Vector2d(-5, 0)).norm(), 0.15);
  EXPECT_LT((g.means[1 - j] - Eigen::Vector2d(6, 3)).norm(), 0.1);
  EXPECT_LT((g.covariances[j] - Eigen::MatrixXd(c1)).norm(), 0.1 * c1.norm());
  EXPECT_LT((g.covariances[1 - j] - Eigen::MatrixXd(c2)).norm(), 0.1 * c2.norm());
  // Deterministic for a seed.
  EXPECT_EQ(fitGmm(data, o).means[0], g.means[0]);
  EXPECT_THROW(fitGmm(Eigen::MatrixXd::Zero(3, 2), o), InvalidInput);
}

// GMR of one joint Gaussian is the textbook conditional.
TEST(Gmm, ConditionMatchesGaussianConditional) {
  GaussianMixture joint;
  Eigen::Matrix3d s;
  s << 4.0, 1.0, -2.0, 1.0, 3.0, 0.5, -2.0, 0.5, 5.0;
  joint.weights = {1.0};
  joint.means = {Eigen::Vector3d(10.0, 1.0, -1.0)};
  joint.covariances = {s};
  const GaussianMixture c = condition(joint, Eigen::VectorXd::Constant(1, 13.0));
  ASSERT_EQ(c.size(), 1u);
  const Eigen::Vector2d expected_mean =
      Eigen::Vector2d(1.0, -1.0) + s.block<2, 1>(1, 0) / 4.0 * 3.0;
  const Eigen::Matrix2d expected_cov =
      s.block<2, 2>(1, 1) - s.block<2, 1>(1, 0) * s.block<1, 2>(0, 1) / 4.0;
  EXPECT_LT((c.means[0] - expected_mean).norm(), 1e-12);
  EXPECT_LT((c.covariances[0] - expected_cov).norm(), 1e-12);
}

// GMR over a fitted GMM of a linear-Gaussian model y = a t + b + noise recovers a t + b, and
// the weights select the right branch of a two-branch model.
TEST(Gmm, RegressionRecoversLinearTrendAndBranches) {
  Rng rng(9);
  std::uniform_real_distribution<double> ut(0.0, 100.0);
  std::normal_distribution<double> z(0.0, 1.0);
  const Eigen::Index n = 4000;
  Eigen::MatrixXd data(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = ut(rng);
    data.row(i) << t, 2.0 * t + 5.0 + z(rng), -t + 3.0 * z(rng);
  }
  EmOptions o;
  o.components = 3;
  const GaussianMixture g = fitGmm(data, o);
  for (double t : {20.0, 50.0, 80.0}) {
    const GaussianMixture c = condition(g, Eigen::VectorXd::Constant(1, t));
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (std::size_t j = 0; j < c.size(); ++j)
      mean += c.weights[j] * c.means[j];
    EXPECT_NEAR(mean(0), 2.0 * t + 5.0, 0.5) << t;
    EXPECT_NEAR(mean(1), -t, 1.0) << t;
  }
}

TEST(Gmm, MixtureSamplesHaveTheMixtureMoments) {
  GaussianMixture m;
  m.weights = {0.25, 0.75};
  m.means = {Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 0)};
  m.covariances = {Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity() * 4.0};
  Rng rng(1);
  const PointMatrix p = sampleMixture2d(m, 100000, rng);
  EXPECT_NEAR(p.col(0).mean(), 3.0, 0.03);
  EXPECT_NEAR(p.col(1).mean(), 0.0, 0.03);
}

EvaluationConfig smallConfig() {
  EvaluationConfig c;
  c.family = "sensor";
  c.methods = parseMethodList("bb:100,ilp:100,gauss:50", test::generators());
  c.runtime = test::learnedRuntime();
  c.alphas = {0.8, 0.95};
  c.tasks = 6;
  c.truth = 5000;
  c.pool = 4000;
  return c;
}

TEST(Evaluation, DeterministicAcrossThreadsAndMethodLists) {
  EvaluationConfig c = smallConfig();
  c.threads = 1;
  const EvaluationResult one = evaluate(c);
  c.threads = 2;
  const EvaluationResult two = evaluate(c);
  ASSERT_EQ(one.rows.size(), 6u);
  for (std::size_t k = 0; k < one.rows.size(); ++k) {
    EXPECT_EQ(one.rows[k].mae_pp, two.rows[k].mae_pp);
    EXPECT_EQ(one.rows[k].mean_area, two.rows[k].mean_area);
  }
  // ilp:100 alone sees the same draws as in the longer list.
  c.methods = parseMethodList("ilp:100", test::generators());
  c.runtime = test::learnedRuntime();
  const EvaluationResult alone = evaluate(c);
  EXPECT_EQ(alone.rows[0].mean_area, one.rows[2].mean_area);
  EXPECT_EQ(alone.rows[1].max_coverage, one.rows[3].max_coverage);
}

TEST(Evaluation, RowsAreConsistent) {
  EvaluationConfig c = smallConfig();
  c.protocol = Protocol::kFamily;
  c.instances = 3;
  const EvaluationResult r = evaluate(c);
  EXPECT_EQ(r.instances, 3);
  for (const EvaluationRow& row : r.rows) {
    EXPECT_EQ(row.tasks, 6);
    EXPECT_LE(row.min_coverage, row.max_coverage);
    EXPECT_GE(row.rmse_pp + 1e-12, row.mae_pp);  // RMS >= mean absolute
    EXPECT_NEAR(row.rmse_pp, 100.0 * std::sqrt(row.mse), 1e-9);
    // A share of the 6 tasks: k / 6 for a whole k.
    EXPECT_NEAR(row.correctness * row.tasks, std::round(row.correctness * row.tasks), 1e-9);
  }
  // Each method's spaces grow with alpha (rows: methods outer, alphas inner).
  const std::size_t na = c.alphas.size();
  for (std::size_t m = 0; m < r.rows.size() / na; ++m) {
    for (std::size_t a = 1; a < na; ++a)
      EXPECT_GT(r.rows[m * na + a].mean_area, r.rows[m * na + a - 1].mean_area)
          << r.rows[m * na].method;
  }
  // bb with 100 samples overshoots on these crescents: coverage above alpha in every task.
  EXPECT_EQ(r.rows[0].correctness, 1.0);
}

TEST(Evaluation, ExampleTaskMatchesTheEvaluation) {
  EvaluationConfig c = smallConfig();
  c.tasks = 1;
  const EvaluationResult r = evaluate(c);
  const TaskExample ex = exampleTask(c, 0.95);
  ASSERT_EQ(ex.polygons.size(), 3u);
  EXPECT_DOUBLE_EQ(ex.polygons[1].area(), r.rows[3].mean_area);
  EXPECT_DOUBLE_EQ(ex.coverage[1], r.rows[3].min_coverage);
  EXPECT_EQ(ex.visible[0].rows(), 100);
  EXPECT_THROW(exampleTask(c, 0.5), InvalidInput);
}

TEST(Evaluation, RefusesBadConfigurations) {
  EXPECT_THROW(parseMethodList("bb100", test::generators()), InvalidInput);
  EXPECT_THROW(parseMethodList("bb:", test::generators()), InvalidInput);
  EXPECT_THROW(parseMethodList("bb:abc", test::generators()), InvalidInput);
  EXPECT_THROW(parseMethodList("bb:5", test::generators()), InvalidInput);
  EXPECT_THROW(parseMethodList("magic:100", test::generators()), InvalidInput);
  EXPECT_THROW(parseMethodList("", test::generators()), InvalidInput);
  EXPECT_THROW(parseProtocol("both"), InvalidInput);
  EvaluationConfig c = smallConfig();
  c.family = "weather";
  EXPECT_THROW(validate(c), InvalidInput);
  c = smallConfig();
  c.tasks = 0;
  EXPECT_THROW(validate(c), InvalidInput);
  c = smallConfig();
  c.alphas = {0.9, 1.0};
  EXPECT_THROW(validate(c), InvalidInput);
  c = smallConfig();
  c.methods = parseMethodList("bb:5000", test::generators());  // more than the pool of 4000
  EXPECT_THROW(validate(c), InvalidInput);
}

TEST(Evaluation, StreamsAreSeparatedByTag) {
  EXPECT_NE(streamSeed("evaluate/instance", 1, 0), streamSeed("train/instance", 1, 0));
  EXPECT_EQ(streamSeed("evaluate/instance", 1, 0), evaluationInstanceSeed(1, 0));
  EXPECT_NE(evaluationInstanceSeed(1, 0), evaluationInstanceSeed(1, 1));
  EXPECT_NE(evaluationInstanceSeed(1, 0), evaluationInstanceSeed(2, 0));
}

}  // namespace
}  // namespace obspace::scenarios

namespace obspace::scenarios {
namespace {

// --calibrate-to: bb overshoots alpha on the crescents, so equal-correctness calibration shrinks
// it (scale < 1), and the calibrated spaces are smaller but still mostly above alpha.
TEST(Evaluation, CalibrationToEqualCorrectness) {
  EvaluationConfig c;
  c.family = "sensor";
  c.protocol = Protocol::kFamily;
  c.methods = parseMethodList("bb:100", test::generators());
  c.runtime = test::learnedRuntime();
  c.alphas = {0.8};
  c.tasks = 30;
  c.truth = 5000;
  c.pool = 3000;
  c.instances = 5;
  const EvaluationResult raw = evaluate(c);
  c.calibrate = 0.9;
  c.calibration_instances = 5;
  c.calibration_tasks = 40;
  const EvaluationResult cal = evaluate(c);
  EXPECT_EQ(raw.rows[0].scale, 1.0);
  EXPECT_LT(cal.rows[0].scale, 1.0);
  EXPECT_LT(cal.rows[0].mean_area, raw.rows[0].mean_area);
  EXPECT_LT(cal.rows[0].correctness, raw.rows[0].correctness + 1e-12);
  EXPECT_GE(cal.rows[0].correctness, 0.6);
}

}  // namespace
}  // namespace obspace::scenarios
