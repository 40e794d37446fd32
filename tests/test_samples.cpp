#include <gtest/gtest.h>

#include <limits>

#include "test_util.hpp"

namespace obspace {
namespace {

PointMatrix grid(int n) {
  PointMatrix p(n, 2);
  for (int i = 0; i < n; ++i)
    p.row(i) << i % 4, i / 4 * 2.0;
  return p;
}

TEST(Samples, AcceptsASpreadOfPoints) {
  const Samples s(grid(12));
  EXPECT_EQ(s.size(), 12);
  EXPECT_NEAR(s.mean().x(), 1.5, 1e-12);
}

TEST(Samples, RejectsNonFiniteNamingTheRow) {
  PointMatrix p = grid(12);
  p(5, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    Samples s(p);
    FAIL() << "NaN accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("sample 5"), std::string::npos) << e.what();
  }
  p(5, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Samples{p}, InvalidInput);
}

TEST(Samples, RejectsTooFew) {
  EXPECT_THROW(Samples{grid(Samples::kMinCount - 1)}, InvalidInput);
  EXPECT_NO_THROW(Samples{grid(Samples::kMinCount)});
}

TEST(Samples, RejectsIdenticalAndCollinear) {
  PointMatrix same(20, 2);
  same.col(0).setConstant(3.0);
  same.col(1).setConstant(-1.0);
  EXPECT_THROW(Samples{same}, InvalidInput);
  PointMatrix line(20, 2);
  for (int i = 0; i < 20; ++i)
    line.row(i) << i, 2.0 * i + 1.0;
  EXPECT_THROW(Samples{line}, InvalidInput);
  PointMatrix vertical(20, 2);
  for (int i = 0; i < 20; ++i)
    vertical.row(i) << 5.0, i;
  EXPECT_THROW(Samples{vertical}, InvalidInput);
}

// Found by fuzzing (tests/fuzz/corpus/generators/regression_kde_nan.bin): coordinates near 1e6 m
// spread below their floating-point resolution, and huge ones whose squares overflow, made NaN
// KDE grids. Both are refused at the edge now, with the reason.
TEST(Samples, RejectsHugeCoordinatesAndSpreadsBelowTheirPrecision) {
  PointMatrix p = grid(12);
  p(3, 0) = 2e12;
  EXPECT_THROW(Samples{p}, InvalidInput);
  PointMatrix far = grid(12);
  far.array() *= 1e-8;
  far.col(0).array() += 1e6;
  try {
    Samples s(far);
    FAIL() << "a 1e-8 m spread at 1e6 m accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("floating-point precision"), std::string::npos)
        << e.what();
  }
  PointMatrix ok = grid(12);
  ok.array() *= 1e-4;  // 0.1 mm at 1e6 m: resolved
  ok.col(0).array() += 1e6;
  EXPECT_NO_THROW(Samples{ok});
  PointMatrix tiny = grid(12);
  tiny.array() *= 1e-9;  // a nanometre spread at the origin is fine
  EXPECT_NO_THROW(Samples{tiny});
}

TEST(MinMaxNormalizer, MapsToUnitSquareAndBack) {
  const Samples s(test::mixture(500, 3));
  const MinMaxNormalizer norm(s);
  const PointMatrix u = norm.normalize(s.points());
  EXPECT_DOUBLE_EQ(u.col(0).minCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(u.col(1).minCoeff(), 0.0);
  EXPECT_NEAR(u.col(0).maxCoeff(), 1.0, 1e-15);
  EXPECT_NEAR(u.col(1).maxCoeff(), 1.0, 1e-15);
  EXPECT_LT((norm.denormalize(u) - s.points()).cwiseAbs().maxCoeff(), 1e-12);
  const Point2 p(7.0, -4.0);
  EXPECT_LT((norm.denormalize(norm.normalize(p)) - p).norm(), 1e-12);
  // Relative positions survive: the mapping is per-axis affine.
  const Point2 a = norm.normalize(Point2(s.points()(0, 0), s.points()(0, 1)));
  EXPECT_NEAR(a.x(), u(0, 0), 1e-15);
}

TEST(Samples, TransformedAppliesAffineMap) {
  const Samples s(grid(12));
  Eigen::Matrix2d A;
  A << 2, 1, 0, 3;
  const Samples t = s.transformed(A, Point2(1, -1));
  EXPECT_LT((t.mean() - (A * s.mean() + Point2(1, -1))).norm(), 1e-12);
  EXPECT_THROW(s.transformed(Eigen::Matrix2d::Zero(), Point2::Zero()), InvalidInput);
}

TEST(Alpha, OnlyOpenUnitInterval) {
  EXPECT_THROW(requireAlpha(0.0), InvalidInput);
  EXPECT_THROW(requireAlpha(1.0), InvalidInput);
  EXPECT_THROW(requireAlpha(-0.2), InvalidInput);
  EXPECT_THROW(requireAlpha(std::numeric_limits<double>::quiet_NaN()), InvalidInput);
  EXPECT_NO_THROW(requireAlpha(0.99));
}

}  // namespace
}  // namespace obspace
