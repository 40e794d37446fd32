#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <obspace/obstacle_space/oracle.hpp>
#include <obspace/scenarios/evaluation.hpp>

#include "learned_runtime.hpp"
#include "test_util.hpp"

namespace obspace {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Area of the alpha ellipse of N(., cov): the smallest convex (indeed any) region holding alpha.
double ellipseArea(const Eigen::Matrix2d& cov, double alpha) {
  return kPi * -2.0 * std::log1p(-alpha) * std::sqrt(cov.determinant());
}

// The analytic case: a Gaussian's smallest convex alpha region is its ellipse. The oracle, fitted
// to 20,000 draws, finds it within 3%, and holds alpha of fresh draws; the KDE's own inflation
// (its alpha highest-density region's hull before scaling, the smoothing's widening) is stated.
TEST(Oracle, FindsAGaussiansEllipse) {
  const Eigen::Matrix2d cov = (Eigen::Matrix2d() << 16.0, 6.0, 6.0, 4.0).finished();
  const Point2 mean(50.0, -20.0);
  const Samples truth(test::gaussian(20000, mean, cov, 7));
  const PointMatrix fresh = test::gaussian(200000, mean, cov, 8);
  for (const double alpha : {0.8, 0.9, 0.95}) {
    const OracleRegions o = oracleRegions(truth, alpha);
    const double ellipse = ellipseArea(cov, alpha);
    EXPECT_NEAR(o.single.space.area() / ellipse, 1.0, 0.03) << alpha;
    EXPECT_EQ(o.single.source, "hdr") << alpha;
    EXPECT_NEAR(o.single.space.coverage(fresh), alpha, 0.01) << alpha;
    // The KDE widens the density: its alpha region's hull holds more than alpha, and is larger.
    EXPECT_GT(o.single.hdr_hull_area, o.single.space.area()) << alpha;
    EXPECT_LT(o.single.hdr_hull_area / ellipse, 1.25) << alpha;
    RecordProperty("kde_inflation_" + std::to_string(alpha), o.single.hdr_hull_area / ellipse);
    // The best parallelogram of a Gaussian is a few percent larger than its ellipse (a square of
    // mass 0.9 of a standard normal: 15.2 against the ellipse's 14.5).
    EXPECT_GT(o.single.parallelogram_area, 1.02 * o.single.space.area()) << alpha;
    EXPECT_LE(o.multi.space.area(), o.single.space.area()) << alpha;
  }
}

// Every oracle holds exactly ceil(alpha n) of the n truth samples it was fitted to.
TEST(Oracle, HoldsExactlyItsShareOfTheTruth) {
  const Samples truth(test::mixture(5000, 3));
  for (const double alpha : {0.8, 0.95}) {
    const OracleRegions o = oracleRegions(truth, alpha);
    const auto want = static_cast<Eigen::Index>(std::ceil(alpha * 5000 - 1e-9));
    EXPECT_EQ(o.single.space.countInside(truth.points()), want) << alpha;
    EXPECT_EQ(o.multi.space.countInside(truth.points()), want) << alpha;
    EXPECT_LE(o.single.space.area(), o.single.parallelogram_area) << alpha;
    EXPECT_LE(o.multi.space.area(), o.single.space.area()) << alpha;
  }
}

// Two far modes: one convex part must span the gap; the multi-part oracle covers each mode with
// its own ellipse-like part, about twice one mode's alpha ellipse.
TEST(Oracle, TwoModesGetTwoParts) {
  const Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 4.0;
  PointMatrix both(20000, 2);
  both.topRows(10000) = test::gaussian(10000, Point2(-40.0, 0.0), cov, 11);
  both.bottomRows(10000) = test::gaussian(10000, Point2(40.0, 0.0), cov, 12);
  const Samples truth(both);
  const OracleRegions o = oracleRegions(truth, 0.9);
  EXPECT_GE(o.multi.space.size(), 2u);  // a narrow density may add a speck of a part
  EXPECT_NEAR(o.multi.space.area() / (2.0 * ellipseArea(cov, 0.9)), 1.0, 0.05);
  EXPECT_GT(o.single.space.area(), 3.0 * o.multi.space.area());
  EXPECT_EQ(o.single.space.size(), 1u);
}

TEST(Oracle, RefusesBadInput) {
  const Samples truth(test::mixture(2000, 1));
  for (const double alpha : {0.0, 1.0, -0.1, std::numeric_limits<double>::quiet_NaN()})
    EXPECT_THROW(oracleRegions(truth, alpha), InvalidInput) << alpha;
  EXPECT_THROW(oracleRegions(Samples(test::mixture(999, 1)), 0.9), InvalidInput);
  OracleOptions bad;
  bad.levels = 0;
  EXPECT_THROW(oracleRegions(truth, 0.9, bad), InvalidInput);
  bad = {};
  bad.kde.grid_size = 4;
  EXPECT_THROW(oracleRegions(truth, 0.9, bad), InvalidInput);
}

// With the oracle, an evaluation adds the two reference rows and every row's ratios to them, the
// same on any thread count; without it, nothing changes.
TEST(Oracle, EvaluationRowsAndRatios) {
  scenarios::EvaluationConfig c;
  c.family = "sensor";
  c.protocol = scenarios::Protocol::kFamily;
  c.instances = 2;
  c.methods = scenarios::parseMethodList("gauss:100,ilp:100", test::generators());
  c.runtime = test::learnedRuntime();
  c.alphas = {0.8, 0.9};
  c.tasks = 4;
  c.truth = 5000;
  c.pool = 4000;
  c.threads = 1;
  const scenarios::EvaluationResult plain = scenarios::evaluate(c);
  c.oracle = true;
  const scenarios::EvaluationResult one = scenarios::evaluate(c);
  c.threads = 2;
  const scenarios::EvaluationResult two = scenarios::evaluate(c);
  ASSERT_EQ(plain.rows.size(), 4u);
  ASSERT_EQ(one.rows.size(), 8u);
  ASSERT_EQ(two.rows.size(), 8u);
  for (std::size_t k = 0; k < one.rows.size(); ++k) {
    EXPECT_EQ(one.rows[k].mean_area, two.rows[k].mean_area) << k;
    EXPECT_EQ(one.rows[k].oracle_ratio_mean, two.rows[k].oracle_ratio_mean) << k;
    EXPECT_TRUE(std::isfinite(one.rows[k].oracle_ratio_median)) << k;
    EXPECT_EQ(one.rows[k].reference, k >= 4) << k;
    if (k < 4) {  // the methods' rows are as without the oracle
      EXPECT_EQ(one.rows[k].mean_area, plain.rows[k].mean_area) << k;
      EXPECT_TRUE(std::isnan(plain.rows[k].oracle_ratio_mean)) << k;
      EXPECT_GT(one.rows[k].multi_oracle_ratio_mean, 0.0) << k;
    }
  }
  EXPECT_EQ(one.rows[4].method, "oracle");
  EXPECT_EQ(one.rows[6].method, "multi-oracle");
  EXPECT_EQ(one.rows[4].samples, 5000);
  EXPECT_DOUBLE_EQ(one.rows[4].oracle_ratio_mean, 1.0);
  EXPECT_DOUBLE_EQ(one.rows[6].multi_oracle_ratio_mean, 1.0);
  EXPECT_LE(one.rows[6].oracle_ratio_mean, 1.0);  // the multi-part one is never larger
  for (std::size_t k = 4; k < 8; ++k)
    EXPECT_NEAR(one.rows[k].min_coverage, one.rows[k].alpha, 1e-3) << k;  // fitted to the truth
  EXPECT_TRUE(one.gaussian_references.empty());  // not certified: no Gaussian reference
}

// Estimation noise alone: a certified Gaussian ellipse from 100 samples is larger than the true
// ellipse, and from 1,000 samples closer to it; without the certificate it is about the true one.
TEST(Oracle, GaussianReferenceShrinksWithMoreSamples) {
  using scenarios::CertificateRule;
  const auto ref = [](Eigen::Index n) {
    return scenarios::gaussianReference(n, 0.9, 0.05, CertificateRule::kConditional, 0.05, 100,
                                        20000, 4, 5);
  };
  const scenarios::GaussianReference r100 = ref(100), r1000 = ref(1000);
  EXPECT_GT(r100.certified, 1.05);
  EXPECT_LT(r100.certified, 1.6);
  EXPECT_NEAR(r100.uncertified, 1.0, 0.03);
  EXPECT_LT(r1000.certified, r100.certified);
  EXPECT_GT(r1000.certified, 1.0);
  EXPECT_THROW(scenarios::gaussianReference(100, 1.0, 0.05, CertificateRule::kConditional, 0.05,
                                            100, 20000, 4, 5),
               InvalidInput);
  EXPECT_THROW(scenarios::gaussianReference(5, 0.9, 0.05, CertificateRule::kConditional, 0.05, 100,
                                            20000, 4, 5),
               InvalidInput);
}

}  // namespace
}  // namespace obspace
