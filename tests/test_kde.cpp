#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>
#include <thread>
#include <vector>

#include "test_util.hpp"

namespace obspace {
namespace {

TEST(Kde, WeightsFormAProbability) {
  const Samples s(test::mixture(800, 2));
  const KdeGrid grid(s, Frame(0.3, 1.2));
  double total = 0.0;
  for (double w : grid.weights()) {
    ASSERT_GE(w, 0.0);
    total += w;
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_EQ(grid.size(), 128);
}

// The KDE's mean equals the sample mean: binning and a symmetric kernel keep the first moment.
TEST(Kde, KeepsTheSampleMean) {
  const Samples s(test::mixture(2000, 6));
  for (const Frame& f : {Frame::axisAligned(), Frame(0.7, 1.0)}) {
    const KdeGrid grid(s, f);
    Point2 q = Point2::Zero();
    for (int i = 0; i < grid.size(); ++i) {
      for (int j = 0; j < grid.size(); ++j) {
        q += grid.weight(i, j) *
             (grid.lo() + Point2((i + 0.5) * grid.cell().x(), (j + 0.5) * grid.cell().y()));
      }
    }
    EXPECT_LT((f.toWorld(q) - s.mean()).norm(), 1e-6 * 30.0);
  }
}

// For a correlated Gaussian the alpha highest-density region is the ellipse of area
// pi * chi2_2(alpha) * sqrt(det Sigma), chi2_2(alpha) = -2 ln(1 - alpha).
TEST(Kde, HighestDensityAreaMatchesGaussianEllipse) {
  const Eigen::Matrix2d cov = test::correlatedCov();
  const Samples s(test::gaussian(50000, Point2(100, -40), cov, 13));
  const KdeGrid axis(s, Frame::axisAligned());
  const KdeGrid skewed(s, Frame(1.1, 0.9));
  for (double alpha : {0.5, 0.8, 0.9, 0.95, 0.99}) {
    const double ellipse =
        std::numbers::pi * -2.0 * std::log1p(-alpha) * std::sqrt(cov.determinant());
    EXPECT_NEAR(axis.hdrArea(alpha) / ellipse, 1.0, 0.05) << "alpha " << alpha;
    std::printf("alpha %.2f: HDR area / ellipse %.4f\n", alpha, axis.hdrArea(alpha) / ellipse);
    EXPECT_NEAR(skewed.hdrArea(alpha) / ellipse, 1.0, 0.05) << "alpha " << alpha;
  }
}

TEST(Kde, BandwidthRules) {
  const Samples s(test::mixture(1000, 1));
  KdeOptions scott, silverman, half;
  silverman.rule = BandwidthRule::kSilverman;
  half.bandwidth_scale = 0.5;
  const Eigen::Matrix2d hs = bandwidthMatrix(s, scott);
  EXPECT_LT((hs - std::pow(1000.0, -1.0 / 3.0) * s.covariance()).norm(), 1e-9);
  EXPECT_LT((bandwidthMatrix(s, silverman) - hs).norm(), 1e-12);  // the same in 2-D
  EXPECT_LT((bandwidthMatrix(s, half) - 0.25 * hs).norm(), 1e-12);
}

TEST(Kde, RejectsBadOptions) {
  const Samples s(test::mixture(100, 1));
  KdeOptions o;
  o.grid_size = 4;
  EXPECT_THROW(KdeGrid(s, Frame::axisAligned(), o), InvalidInput);
  o = {};
  o.bandwidth_scale = -1.0;
  EXPECT_THROW(KdeGrid(s, Frame::axisAligned(), o), InvalidInput);
  o = {};
  o.padding = 1.0;
  EXPECT_THROW(KdeGrid(s, Frame::axisAligned(), o), InvalidInput);
  EXPECT_THROW(Frame(0.0, 0.0), InvalidInput);
  EXPECT_THROW(Frame(0.0, std::numbers::pi), InvalidInput);
}

// A plan cache (kde.hpp) keeps one set of FFT plans per transform size, and a KDE made with
// cached plans is the KDE made with plans of its own, bit for bit, on any thread; generators made
// directly and by a registry give the same spaces.
TEST(Kde, CachedPlansGiveTheSameEstimate) {
  const Samples a(test::mixture(500, 4)), b(test::mixture(300, 9));
  const FftPlanCache cache;
  EXPECT_EQ(cache.size(), 0u);
  const KdeGrid own(a, Frame::principalAxes(a));
  const KdeGrid cached(a, Frame::principalAxes(a), {}, &cache);
  EXPECT_EQ(own.weights(), cached.weights());
  EXPECT_EQ(cache.size(), 1u);
  const KdeGrid again(a, Frame::axisAligned(), {}, &cache);  // same grid, same transform size
  KdeOptions fine;
  fine.grid_size = 200;
  std::vector<double> threaded;
  std::thread t([&] { threaded = KdeGrid(b, Frame::principalAxes(b), fine, &cache).weights(); });
  t.join();
  EXPECT_EQ(threaded, KdeGrid(b, Frame::principalAxes(b), fine).weights());
  EXPECT_GE(cache.size(), 2u);
  const ConvexPolygon direct = IlpGenerator().generate(a, 0.9);
  const ConvexPolygon made = builtinGenerators().make("ilp")->generate(a, 0.9);
  EXPECT_EQ(direct.vertices(), made.vertices());
}

TEST(Frame, FamilyStartsAtPrincipalAxesAndSpreads) {
  const auto frames = frameFamily(0.4, 64);
  ASSERT_EQ(frames.size(), 64u);
  EXPECT_DOUBLE_EQ(frames[0].theta(), 0.4);
  EXPECT_DOUBLE_EQ(frames[0].skew(), std::numbers::pi / 2);
  double min_skew = std::numbers::pi, max_skew = 0.0;
  for (const Frame& f : frames) {
    EXPECT_GT(f.areaScale(), 0.0);
    min_skew = std::min(min_skew, f.skew());
    max_skew = std::max(max_skew, f.skew());
  }
  EXPECT_LT(min_skew, std::numbers::pi / 4 + 0.1);
  EXPECT_GT(max_skew, std::numbers::pi / 2 - 0.1);
  const Samples s(test::gaussian(2000, Point2::Zero(), test::correlatedCov(), 3));
  EXPECT_NEAR(Frame::principalAxes(s).theta(), std::numbers::pi / 6, 0.05);
}

TEST(Frame, RandomFramesAreSeeded) {
  const auto a = randomFrames(10, 5), b = randomFrames(10, 5), c = randomFrames(10, 6);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(a[k].theta(), b[k].theta());
    EXPECT_EQ(a[k].skew(), b[k].skew());
  }
  EXPECT_NE(a[0].theta(), c[0].theta());
}

}  // namespace
}  // namespace obspace
