#include <gtest/gtest.h>

#include <future>
#include <limits>

#include <obspace/learned/nn.hpp>

#include "learned_runtime.hpp"
#include "test_util.hpp"

#ifndef OBSPACE_SOURCE_DIR
#define OBSPACE_SOURCE_DIR "."
#endif

namespace obspace {
namespace {

const std::vector<std::string> kClassical = {"bb", "ilp", "expert", "optimal", "gauss"};

// Every classical generator gives a valid convex quadrilateral for the bundled example file.
TEST(Generators, QuadrilateralForBundledExample) {
  const Samples s(readPointsCsv(OBSPACE_SOURCE_DIR "/scenarios/examples/motion_arc_2000.csv"));
  for (const std::string& name : kClassical) {
    const GeneratorPtr g = makeGenerator(name);
    EXPECT_EQ(g->name(), name);
    double previous = 0.0;
    for (double alpha : {0.8, 0.9, 0.99}) {
      const ConvexPolygon p = g->generate(s, alpha);  // the constructor validated convexity
      EXPECT_EQ(p.size(), 4u) << name;
      EXPECT_GT(p.area(), previous) << name << ": a larger alpha must give a larger space";
      previous = p.area();
    }
  }
}

TEST(Generators, RefuseBadAlphaAndUnknownNames) {
  const Samples s(test::mixture(200, 1));
  for (const std::string& name : kClassical) {
    const GeneratorPtr g = makeGenerator(name);
    for (double alpha : {0.0, 1.0, -0.5, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
      EXPECT_THROW(g->generate(s, alpha), InvalidInput) << name << " " << alpha;
    }
  }
  try {
    test::generators().make("nope");  // a registry with nn
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "known: bb, expert, gauss, hotelling, ilp, multi, nn, optimal, tolerance"),
              std::string::npos)
        << e.what();
  }
  GeneratorRegistry own;
  EXPECT_THROW(own.add("bb", "dup", {}, nullptr), InvalidInput);
}

// bb: axis-aligned, and holds at least alpha of the KDE mass, so it overshoots sample coverage.
TEST(Generators, BoundingBoxIsAxisAligned) {
  const Samples s(test::gaussian(3000, Point2(5, 5), test::correlatedCov(), 2));
  const ConvexPolygon p = makeGenerator("bb")->generate(s, 0.9);
  for (std::size_t k = 0; k < 4; ++k) {
    const Point2 e = p.vertices()[(k + 1) % 4] - p.vertices()[k];
    EXPECT_LT(std::min(std::abs(e.x()), std::abs(e.y())), 1e-9 * e.norm());
  }
  EXPECT_GE(p.coverage(s.points()), 0.9);
}

// ilp and expert reach coverage >= alpha on the samples they were built from; the expert is
// within its tolerance above alpha.
TEST(Generators, IlpAndExpertReachAlphaOnTheirSamples) {
  const ExpertGenerator expert(ExpertOptions{{}, 16, 0.005});
  for (std::uint64_t seed : {1u, 2u}) {
    const Samples s(test::mixture(20000, seed));
    for (double alpha : {0.8, 0.85, 0.9, 0.95, 0.99}) {
      const ConvexPolygon ilp = makeGenerator("ilp")->generate(s, alpha);
      EXPECT_GE(ilp.coverage(s.points()), alpha) << "ilp " << alpha;
      const ConvexPolygon e = expert.generate(s, alpha);
      const double c = e.coverage(s.points());
      EXPECT_GE(c, alpha) << "expert " << alpha;
      EXPECT_LE(c, alpha + 0.005) << "expert " << alpha;
      for (const ExpertSpace& es : expert.generateMany(s, alpha, 5, 77)) {
        EXPECT_TRUE(es.within_tolerance) << es.coverage;
        EXPECT_NEAR(es.polygon.coverage(s.points()), es.coverage, 1e-3);
      }
    }
  }
}

// ilp is Algorithm 1: the box holds the target mass, but the box one step earlier did not.
TEST(Generators, BoxApproxStopsAtFirstBoxHoldingTheTarget) {
  const Samples s(test::mixture(3000, 4));
  const KdeGrid grid(s, Frame::principalAxes(s));
  const std::vector<int> order = grid.cellsByWeight();
  for (double target : {0.5, 0.9, 0.99}) {
    const BoxApproxResult r = boxApprox(grid, target);
    EXPECT_GE(r.mass, target);
    // The densest cell is inside; replaying one cell fewer gives a box with less than target.
    const int n = grid.size();
    EXPECT_TRUE(order[0] / n >= r.i0 && order[0] / n <= r.i1);
    int i0 = n, i1 = -1, j0 = n, j1 = -1;
    for (int k = 0; k < r.iterations - 1; ++k) {
      i0 = std::min(i0, order[k] / n), i1 = std::max(i1, order[k] / n);
      j0 = std::min(j0, order[k] % n), j1 = std::max(j1, order[k] % n);
    }
    double before = 0.0;
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j)
        before += grid.weight(i, j);
    EXPECT_LT(before, target);
  }
}

// minimumAreaBox is exact: compare with brute force over every box of a small grid.
TEST(Generators, MinimumAreaBoxMatchesBruteForce) {
  KdeOptions small;
  small.grid_size = 16;
  const Samples s(test::mixture(500, 9));
  const KdeGrid grid(s, Frame(0.5, 1.2), small);
  for (double target : {0.3, 0.7, 0.9}) {
    const BoxApproxResult r = minimumAreaBox(grid, target);
    long best = 1 << 30;
    for (int i0 = 0; i0 < 16; ++i0)
      for (int i1 = i0; i1 < 16; ++i1)
        for (int j0 = 0; j0 < 16; ++j0)
          for (int j1 = j0; j1 < 16; ++j1) {
            double m = 0.0;
            for (int i = i0; i <= i1; ++i)
              for (int j = j0; j <= j1; ++j)
                m += grid.weight(i, j);
            if (m >= target)
              best = std::min(best, long(i1 - i0 + 1) * (j1 - j0 + 1));
          }
    EXPECT_EQ(long(r.i1 - r.i0 + 1) * (r.j1 - r.j0 + 1), best) << target;
    EXPECT_GE(r.mass, target);
  }
}

// For N(mu, Sigma) the best principal-axis rectangle has half-widths c sigma_i with
// (2 Phi(c) - 1)^2 = alpha: area 4 c^2 sigma_1 sigma_2. optimal must land within 5% of it and
// above the KDE's highest-density area, the bound no region can beat.
TEST(Generators, OptimalMatchesClosedFormGaussianRectangle) {
  const Eigen::Matrix2d cov = test::correlatedCov();
  const Samples s(test::gaussian(50000, Point2(-20, 70), cov, 17));
  const OptimalGenerator optimal;
  for (double alpha : {0.8, 0.9, 0.95, 0.99}) {
    const double c = test::normalQuantile(0.5 * (1.0 + std::sqrt(alpha)));
    const double closed = 4.0 * c * c * std::sqrt(cov.determinant());
    const double area = optimal.generate(s, alpha).area();
    EXPECT_NEAR(area / closed, 1.0, 0.05) << "alpha " << alpha;
    EXPECT_GT(area, optimal.hdrArea(s, alpha)) << "alpha " << alpha;
    std::printf("alpha %.2f: optimal / closed-form rectangle %.4f\n", alpha, area / closed);
  }
}

// gauss: the chi-square ellipse's rectangle, in closed form.
TEST(Generators, GaussIsTheEllipseRectangle) {
  const Eigen::Matrix2d cov = test::correlatedCov();
  const Samples s(test::gaussian(4000, Point2(1, 2), cov, 5));
  const double alpha = 0.9;
  const ConvexPolygon p = makeGenerator("gauss")->generate(s, alpha);
  const double r2 = -2.0 * std::log(1.0 - alpha);
  EXPECT_NEAR(p.area(), 4.0 * r2 * std::sqrt(s.covariance().determinant()), 1e-9 * p.area());
  EXPECT_LT((p.centroid() - s.mean()).norm(), 1e-9);
  const PointMatrix truth = test::gaussian(100000, Point2(1, 2), cov, 99);
  EXPECT_GT(p.coverage(truth), alpha);  // the rectangle holds the ellipse
}

// An affine map of the samples maps each polygon so that its coverage is unchanged: bb under
// maps that keep the axes (it is axis-aligned by definition), the frame-based methods under
// similarities (their frames follow the principal axes).
double coverageShift(const std::string& name, const Eigen::Matrix2d& A, const Point2& b) {
  const Samples s(test::mixture(2000, 12));
  const PointMatrix truth = test::mixture(50000, 13);
  const PointMatrix truth_t = (truth * A.transpose()).rowwise() + b.transpose();
  const GeneratorPtr g = makeGenerator(name);
  const double c0 = g->generate(s, 0.9).coverage(truth);
  const double c1 = g->generate(s.transformed(A, b), 0.9).coverage(truth_t);
  return std::abs(c1 - c0);
}

TEST(Generators, AffineMapsKeepCoverage) {
  Eigen::Matrix2d axis;  // per-axis scale with a flip
  axis << -3.0, 0.0, 0.0, 0.25;
  const double t = 0.7;
  Eigen::Matrix2d similarity;
  similarity << 2.0 * std::cos(t), -2.0 * std::sin(t), 2.0 * std::sin(t), 2.0 * std::cos(t);
  const Point2 b(1e3, -250.0);
  for (const std::string& name : kClassical) {
    EXPECT_LT(coverageShift(name, axis, b), 0.003) << name << " under an axis-aligned map";
  }
  for (const char* name : {"ilp", "expert", "optimal", "gauss"}) {
    EXPECT_LT(coverageShift(name, similarity, b), 0.003) << name << " under a similarity";
  }
}

// Deterministic: the same seed gives the same samples and bit-identical polygons, also when the
// same generator serves two threads at once.
TEST(Generators, SameSeedSameOutputAcrossThreads) {
  for (const std::string& name : kClassical) {
    const GeneratorPtr g = makeGenerator(name);
    const Samples a(test::mixture(1500, 31)), b(test::mixture(1500, 31));
    auto run = [&](const Samples& s) { return g->generate(s, 0.85).vertices(); };
    auto fa = std::async(std::launch::async, run, std::cref(a));
    auto fb = std::async(std::launch::async, run, std::cref(b));
    const auto va = fa.get(), vb = fb.get();
    ASSERT_EQ(va.size(), vb.size());
    for (std::size_t k = 0; k < va.size(); ++k)
      EXPECT_EQ(va[k], vb[k]) << name;
  }
  const ExpertGenerator expert;
  const Samples s(test::mixture(3000, 8));
  const auto m1 = expert.generateMany(s, 0.9, 4, 123), m2 = expert.generateMany(s, 0.9, 4, 123);
  const auto m3 = expert.generateMany(s, 0.9, 4, 124);
  for (std::size_t k = 0; k < m1.size(); ++k) {
    EXPECT_EQ(m1[k].polygon.vertices(), m2[k].polygon.vertices());
  }
  EXPECT_NE(m1[0].polygon.vertices(), m3[0].polygon.vertices());
}

}  // namespace
}  // namespace obspace

namespace obspace {
namespace {

// The default coarse-to-fine optimal stays within 1.5% of an exhaustive search over 256 frames on
// the full grid (docs/method.md reports the worst ratio this test prints).
TEST(Generators, CoarseToFineOptimalMatchesExhaustiveSearch) {
  const OptimalGenerator fast;
  const OptimalGenerator exhaustive(OptimalOptions{{}, 256, 0});
  double worst = 0.0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Eigen::Matrix2d shear;
    shear << 1.0, 0.4 * (seed - 1.0), 0.0, 1.0;
    const PointMatrix p = seed == 2
                              ? test::gaussian(2000, Point2::Zero(), test::correlatedCov(), seed)
                              : test::mixture(2000, seed);
    const Samples s(PointMatrix(p * shear.transpose()));
    for (double alpha : {0.8, 0.95}) {
      const double ratio = fast.generate(s, alpha).area() / exhaustive.generate(s, alpha).area();
      worst = std::max(worst, ratio);
      EXPECT_LT(ratio, 1.015) << "seed " << seed << " alpha " << alpha;
    }
  }
  std::printf("coarse-to-fine / exhaustive-256 area, worst: %.4f\n", worst);
}

}  // namespace
}  // namespace obspace

namespace obspace {
namespace {

TEST(Tolerance, RankIsTheBinomialOrderStatistic) {
  EXPECT_EQ(toleranceRank(50, 0.9, 0.05), 49);  // P(Bin(50, 0.9) <= 48) >= 0.95 first at r = 49
  EXPECT_EQ(toleranceRank(100, 0.9, 0.05), 96);
  EXPECT_EQ(toleranceRank(59, 0.95, 0.05), 59);  // 0.95^59 <= 0.05: the largest of 59
  EXPECT_THROW(toleranceRank(58, 0.95, 0.05), InvalidInput);
  EXPECT_THROW(toleranceRank(50, 0.9, 0.0), InvalidInput);
}

TEST(Tolerance, GaugeIsTheScaleThatReachesThePoint) {
  const ConvexPolygon sq = test::square(-1, -1, 2);  // centroid 0
  EXPECT_NEAR(gauge(sq, Point2(0.5, 0.0)), 0.5, 1e-12);
  EXPECT_NEAR(gauge(sq, Point2(3.0, -2.0)), 3.0, 1e-12);
  EXPECT_NEAR(gauge(sq, Point2(0.0, 0.0)), 0.0, 1e-12);
  const Point2 p(1.7, 0.4);
  EXPECT_TRUE(sq.scaled(gauge(sq, p) * (1 + 1e-9)).contains(p));
  EXPECT_FALSE(sq.scaled(gauge(sq, p) * (1 - 1e-9)).contains(p));
}

// The guarantee on a distribution with a known answer: over 400 tasks of 100 samples of a
// correlated Gaussian, the share of spaces whose true coverage (20,000 fresh samples) reaches
// alpha is at least 1 - delta = 0.95 up to 3 binomial sd (0.011).
TEST(Tolerance, CoversAlphaWithProbabilityOneMinusDelta) {
  const ToleranceGenerator g(ToleranceOptions{0.05, 1});
  const PointMatrix truth = test::gaussian(20000, Point2(3, -2), test::correlatedCov(), 99);
  for (double alpha : {0.8, 0.9, 0.95}) {
    int ok = 0;
    for (int t = 0; t < 400; ++t) {
      const Samples s(test::gaussian(100, Point2(3, -2), test::correlatedCov(), 1000 + t));
      ok += g.generate(s, alpha).coverage(truth) >= alpha;
    }
    EXPECT_GE(ok / 400.0, 0.95 - 0.033) << "alpha " << alpha;
  }
  EXPECT_THROW(
      g.generate(Samples(test::gaussian(60, Point2(0, 0), test::correlatedCov(), 1)), 0.95),
      InvalidInput);  // 40 calibration points cannot certify 0.95
}

}  // namespace
}  // namespace obspace
