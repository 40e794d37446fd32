#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include <string>

#include <obspace/obstacle_space/error.hpp>

#include "test_util.hpp"

namespace obspace {
namespace {

ConvexPolygon unitSquare() {
  return ConvexPolygon({Point2(0, 0), Point2(1, 0), Point2(1, 1), Point2(0, 1)});
}

TEST(ConvexPolygon, AreaCentroidContainment) {
  const ConvexPolygon sq = unitSquare();
  EXPECT_DOUBLE_EQ(sq.area(), 1.0);
  EXPECT_LT((sq.centroid() - Point2(0.5, 0.5)).norm(), 1e-12);
  EXPECT_TRUE(sq.contains(Point2(0.5, 0.5)));
  EXPECT_TRUE(sq.contains(Point2(1.0, 0.5)));  // closed: the boundary is inside
  EXPECT_FALSE(sq.contains(Point2(1.0001, 0.5)));
  const ConvexPolygon tri({Point2(0, 0), Point2(4, 0), Point2(0, 3)});
  EXPECT_DOUBLE_EQ(tri.area(), 6.0);
  EXPECT_DOUBLE_EQ(sq.distance(Point2(0.5, 0.5)), 0.0);
  EXPECT_DOUBLE_EQ(sq.distance(Point2(3.0, 0.5)), 2.0);
  EXPECT_DOUBLE_EQ(sq.distance(Point2(4.0, 5.0)), 5.0);
}

TEST(ConvexPolygon, RejectsInvalidVertexLists) {
  // clockwise
  EXPECT_THROW(ConvexPolygon({Point2(0, 0), Point2(0, 1), Point2(1, 1), Point2(1, 0)}),
               InvalidInput);
  // non-convex (dart)
  EXPECT_THROW(ConvexPolygon({Point2(0, 0), Point2(2, 0), Point2(1, 0.5), Point2(2, 2)}),
               InvalidInput);
  // too few, collinear, repeated, non-finite
  EXPECT_THROW(ConvexPolygon({Point2(0, 0), Point2(1, 0)}), InvalidInput);
  EXPECT_THROW(ConvexPolygon({Point2(0, 0), Point2(1, 0), Point2(2, 0)}), InvalidInput);
  EXPECT_THROW(ConvexPolygon({Point2(0, 0), Point2(1, 0), Point2(1, 0), Point2(0, 1)}),
               InvalidInput);
  EXPECT_THROW(ConvexPolygon({Point2(0, 0), Point2(NAN, 0), Point2(0, 1)}), InvalidInput);
  // a pentagram turns left at every vertex but winds twice
  std::vector<Point2> star;
  for (int k = 0; k < 5; ++k) {
    const double t = 2.0 * std::numbers::pi * (2 * k) / 5.0;
    star.emplace_back(std::cos(t), std::sin(t));
  }
  EXPECT_THROW(ConvexPolygon{star}, InvalidInput);
}

TEST(ConvexPolygon, ParallelogramIsCounterClockwiseEitherWay) {
  const ConvexPolygon a = ConvexPolygon::parallelogram(Point2(0, 0), Point2(2, 0), Point2(1, 1));
  const ConvexPolygon b = ConvexPolygon::parallelogram(Point2(0, 0), Point2(1, 1), Point2(2, 0));
  EXPECT_DOUBLE_EQ(a.area(), 2.0);
  EXPECT_DOUBLE_EQ(b.area(), 2.0);
  EXPECT_THROW(ConvexPolygon::parallelogram(Point2(0, 0), Point2(1, 1), Point2(2, 2)),
               InvalidInput);
}

TEST(ConvexPolygon, HullHoldsEveryPoint) {
  const PointMatrix p = test::mixture(300, 5);
  std::vector<Point2> pts;
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    pts.emplace_back(p(i, 0), p(i, 1));
  const ConvexPolygon hull = ConvexPolygon::convexHull(pts);
  EXPECT_EQ(hull.countInside(p), p.rows());
  EXPECT_GE(hull.size(), 5u);
}

// Points a hair off a line (Minkowski blends of random polygons give such sets: the 3-D tubes'
// cross-sections) once made a hull that its own constructor refused as not strictly convex.
TEST(ConvexPolygon, HullOfNearlyCollinearPointsIsValid) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 2000; ++n) {
    std::vector<Point2> pts;
    const Point2 a(100.0 * u(rng), 100.0 * u(rng)), d(u(rng), u(rng));
    for (int k = 0; k < 12; ++k) {  // on the line a + s d, off it by 1e-15 of the extent or so
      const double s = 50.0 * u(rng);
      pts.push_back(a + s * d + 1e-13 * u(rng) * Point2(-d.y(), d.x()));
    }
    pts.push_back(a + Point2(5.0 * u(rng), 5.0 * u(rng)));  // one point well off the line
    pts.push_back(a + Point2(5.0 * u(rng), 5.0 * u(rng)));
    try {
      const ConvexPolygon hull = ConvexPolygon::convexHull(pts);
      EXPECT_GE(hull.size(), 3u);
      for (const Point2& p : pts)
        EXPECT_LT(hull.distance(p), 1e-9) << "case " << n;
    } catch (const InvalidInput& e) {
      // Only a hull with no area may be refused.
      EXPECT_NE(std::string(e.what()).find("no area"), std::string::npos)
          << "case " << n << ": " << e.what();
    }
  }
}

TEST(ConvexPolygon, BatchedCountMatchesPointTest) {
  const PointMatrix p = test::mixture(5000, 8);
  const ConvexPolygon poly =
      ConvexPolygon::parallelogram(Point2(-10, -8), Point2(35, 5), Point2(-4, 22));
  Eigen::Index expected = 0;
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    expected += poly.contains(Point2(p(i, 0), p(i, 1)));
  EXPECT_EQ(poly.countInside(p), expected);
  EXPECT_GT(expected, 500);
  EXPECT_LT(expected, 4500);
}

// For X ~ N(0, diag(s1^2, s2^2)), the box [a0, a1] x [b0, b1] holds
// (Phi(a1/s1) - Phi(a0/s1)) (Phi(b1/s2) - Phi(b0/s2)); the Monte Carlo share must agree within
// 4 binomial standard errors.
TEST(ConvexPolygon, BoxCoverageUnderGaussianMatchesNormalCdfs) {
  const double s1 = 2.0, s2 = 0.5;
  const Eigen::Index n = 200000;
  const PointMatrix x =
      test::gaussian(n, Point2::Zero(), Eigen::Vector2d(s1 * s1, s2 * s2).asDiagonal(), 21);
  struct Box {
    double a0, a1, b0, b1;
  };
  for (const Box& b : {Box{-2, 2, -0.5, 0.5}, Box{-1, 3, -0.2, 1.0}, Box{0.5, 4, -1, 0.1}}) {
    const ConvexPolygon poly(
        {Point2(b.a0, b.b0), Point2(b.a1, b.b0), Point2(b.a1, b.b1), Point2(b.a0, b.b1)});
    const double p = (test::normalCdf(b.a1 / s1) - test::normalCdf(b.a0 / s1)) *
                     (test::normalCdf(b.b1 / s2) - test::normalCdf(b.b0 / s2));
    const double se = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(poly.coverage(x), p, 4 * se);
  }
}

// coverage(A P + b, A X + b) == coverage(P, X), reflections included.
TEST(ConvexPolygon, CoverageIsAffineInvariant) {
  const PointMatrix x = test::mixture(20000, 9);
  const ConvexPolygon poly(
      {Point2(-5, -6), Point2(20, -3), Point2(33, 10), Point2(8, 15), Point2(-9, 4)});
  const double base = poly.coverage(x);
  ASSERT_GT(base, 0.2);
  ASSERT_LT(base, 0.9);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix2d A;
    A << u(rng), u(rng), u(rng), u(rng);
    if (std::abs(A.determinant()) < 0.1)
      continue;
    const Point2 b(50 * u(rng), 50 * u(rng));
    const PointMatrix xt = (x * A.transpose()).rowwise() + b.transpose();
    const ConvexPolygon pt = poly.transformed(A, b);
    EXPECT_NEAR(pt.area(), poly.area() * std::abs(A.determinant()), 1e-9 * pt.area());
    // Points exactly on an edge may flip by rounding: allow a handful out of 20000.
    EXPECT_NEAR(pt.coverage(xt), base, 5e-4);
  }
}

TEST(ConvexPolygon, EmptyPointSetHasZeroCoverage) {
  EXPECT_EQ(unitSquare().coverage(PointMatrix(0, 2)), 0.0);
}

// The Minkowski mean's support function is the mean of the addends' in every direction, and
// the mean of scaled copies of one polygon about one point is the mean scale's copy.
TEST(ConvexPolygon, MinkowskiMeanAveragesSupportFunctions) {
  const auto support = [](const ConvexPolygon& p, const Point2& u) {
    double h = -1e300;
    for (const Point2& v : p.vertices())
      h = std::max(h, u.dot(v));
    return h;
  };
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<ConvexPolygon> parts;
  for (int k = 0; k < 3; ++k) {
    std::vector<Point2> pts;
    for (int i = 0; i < 12; ++i)
      pts.emplace_back(3.0 * k + n(rng), n(rng) * (1.0 + k));
    parts.push_back(ConvexPolygon::convexHull(pts));
  }
  const ConvexPolygon mean = minkowskiMean(parts);
  for (int d = 0; d < 64; ++d) {
    const double th = 2.0 * std::numbers::pi * d / 64.0;
    const Point2 u(std::cos(th), std::sin(th));
    const double expected =
        (support(parts[0], u) + support(parts[1], u) + support(parts[2], u)) / 3.0;
    EXPECT_NEAR(support(mean, u), expected, 1e-12) << th;
  }
  const ConvexPolygon sq = unitSquare();
  const std::vector<ConvexPolygon> copies{
      sq, sq.transformed(3.0 * Eigen::Matrix2d::Identity(), Point2::Zero())};
  EXPECT_NEAR(minkowskiMean(copies).area(), 4.0, 1e-12);
  const std::vector<ConvexPolygon> one{sq};
  EXPECT_EQ(minkowskiMean(one).vertices(), sq.vertices());
  EXPECT_THROW(minkowskiMean(std::span<const ConvexPolygon>{}), InvalidInput);
}

}  // namespace
// Far from the origin the area and centroid keep their precision (they are computed relative to
// the first vertex: with absolute coordinates at 1e6 m a centroid was off by tenths of a metre).
TEST(ConvexPolygon, AreaAndCentroidFarFromTheOrigin) {
  const Point2 o(1e6, -1e6);
  const ConvexPolygon p({o + Point2(0, 0), o + Point2(7, 1), o + Point2(6, 9), o + Point2(-2, 5)});
  const ConvexPolygon q({Point2(0, 0), Point2(7, 1), Point2(6, 9), Point2(-2, 5)});
  EXPECT_NEAR(p.area(), q.area(), 1e-9 * q.area());
  EXPECT_LT((p.centroid() - o - q.centroid()).norm(), 1e-8);
  EXPECT_LT((p.scaled(1.3).centroid() - o - q.centroid()).norm(), 1e-8);
}

}  // namespace obspace
