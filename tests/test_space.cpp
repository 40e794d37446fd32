// Obstacle spaces of several convex parts, the multi-part generator and the Hotelling baseline.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <obspace/obstacle_space/obstacle_space.hpp>

#include "test_util.hpp"

namespace obspace {
namespace {

ConvexPolygon rotatedBox(const Point2& c, double w, double h, double angle) {
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(angle).toRotationMatrix();
  return ConvexPolygon::parallelogram(c - R * Point2(w / 2, h / 2), R * Point2(w, 0),
                                      R * Point2(0, h));
}

// The union area against a brute-force count on a fine grid of cell centres.
double gridArea(const ObstacleSpace& s, const Point2& lo, const Point2& hi, int n) {
  const Point2 d = (hi - lo) / n;
  long inside = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      inside += s.contains(lo + Point2((i + 0.5) * d.x(), (j + 0.5) * d.y()));
  }
  return static_cast<double>(inside) * d.x() * d.y();
}

TEST(ObstacleSpace, UnionAreaIsExactAgainstABruteForceCount) {
  const ObstacleSpace overlapping({rotatedBox({0, 0}, 4, 2, 0.3), rotatedBox({1, 0.5}, 3, 3, -0.7),
                                   rotatedBox({-0.5, 1}, 2, 5, 1.1), test::square(5, 5, 1)});
  const double exact = overlapping.area();
  const double counted = gridArea(overlapping, {-4, -4}, {7, 7}, 2000);
  EXPECT_NEAR(exact, counted, 2e-3 * exact);
  // The union is smaller than the sum and larger than any part.
  double sum = 0.0, largest = 0.0;
  for (const ConvexPolygon& p : overlapping.parts())
    sum += p.area(), largest = std::max(largest, p.area());
  EXPECT_LT(exact, sum - 1.0);
  EXPECT_GT(exact, largest);
}

TEST(ObstacleSpace, DisjointNestedAndIdenticalParts) {
  const ConvexPolygon a = test::square(0, 0, 2), b = test::square(5, 0, 3);
  EXPECT_DOUBLE_EQ(ObstacleSpace({a, b}).area(), 4.0 + 9.0);
  EXPECT_NEAR(ObstacleSpace({test::square(0, 0, 4), test::square(1, 1, 1)}).area(), 16.0, 1e-12);
  EXPECT_NEAR(ObstacleSpace({a, a, a}).area(), 4.0, 1e-12);
  // Touching along an edge: areas add, the shared edge has none.
  EXPECT_NEAR(ObstacleSpace({a, test::square(2, 0, 2)}).area(), 8.0, 1e-12);
  EXPECT_NEAR(intersectionArea(a, test::square(1, 1, 2)), 1.0, 1e-12);
  EXPECT_THROW(ObstacleSpace(std::vector<ConvexPolygon>{}), InvalidInput);
}

TEST(ObstacleSpace, CoverageContainmentDistanceAndGaugeOfTheUnion) {
  const ObstacleSpace s({test::square(0, 0, 2), test::square(1, 1, 2), test::square(10, 0, 1)});
  PointMatrix p(5, 2);
  p << 0.5, 0.5,  // first only
      1.5, 1.5,   // both overlapping parts: counted once
      10.5, 0.5,  // third
      5.0, 0.5,   // outside
      2.5, 2.5;   // second only
  EXPECT_EQ(s.countInside(p), 4);
  EXPECT_DOUBLE_EQ(s.coverage(p), 0.8);
  EXPECT_TRUE(s.contains(Point2(10.5, 0.5)));
  EXPECT_FALSE(s.contains(Point2(5.0, 0.5)));
  EXPECT_NEAR(s.distance(Point2(5.0, 0.5)), std::sqrt(4.25), 1e-12);  // the second's corner (3, 1)
  EXPECT_DOUBLE_EQ(s.distance(Point2(0.5, 0.5)), 0.0);
  // The gauge is the smallest part gauge: a point is in scaled(g) exactly from g on.
  const Point2 q(6.0, 0.5);
  const double g = s.gauge(q);
  EXPECT_TRUE(s.scaled(g * (1 + 1e-9)).contains(q));
  EXPECT_FALSE(s.scaled(g * (1 - 1e-6)).contains(q));
  // One part: every query equals the polygon's.
  const ConvexPolygon one = test::square(0, 0, 2);
  const ObstacleSpace single(one);
  EXPECT_EQ(single.countInside(p), one.countInside(p));
  EXPECT_DOUBLE_EQ(single.area(), one.area());
  EXPECT_EQ(single.hull().vertices(), one.vertices());
  // The hull holds every part.
  const ConvexPolygon h = s.hull();
  for (const ConvexPolygon& part : s.parts()) {
    for (const Point2& v : part.vertices())
      EXPECT_TRUE(h.contains(v));
  }
}

TEST(ObstacleSpace, ScaledSpacesAreNestedSoCoverageGrowsWithTheScale) {
  const ObstacleSpace s({rotatedBox({0, 0}, 4, 2, 0.3), rotatedBox({6, 1}, 2, 3, -0.4)});
  const PointMatrix pts = test::gaussian(4000, Point2(3, 0.5), Eigen::Matrix2d::Identity() * 9, 5);
  double last = -1.0;
  for (double sc = 0.25; sc < 4.0; sc *= 1.3) {
    const double c = s.scaled(sc).coverage(pts);
    EXPECT_GE(c, last);
    last = c;
  }
  const double target = 0.6;
  const double need = coverageScale(s, pts, target, 0.05, 20.0);
  EXPECT_GT(s.scaled(need).coverage(pts), target);
  EXPECT_LE(s.scaled(need * 0.999).coverage(pts), target);
}

// Two well separated lobes of unequal weight.
PointMatrix twoLobes(Eigen::Index n, std::uint64_t seed) {
  const PointMatrix a = test::gaussian(n, Point2(0, 0), Eigen::Matrix2d::Identity(), seed);
  const PointMatrix b =
      test::gaussian(n, Point2(40, 10), Eigen::Vector2d(4, 1).asDiagonal(), seed + 1);
  PointMatrix p(n, 2);
  std::mt19937_64 rng(seed + 2);
  std::bernoulli_distribution pick(0.4);
  for (Eigen::Index i = 0; i < n; ++i)
    p.row(i) = pick(rng) ? b.row(i) : a.row(i);
  return p;
}

TEST(Multi, OnePartIsExactlyTheBaseMethod) {
  const Samples s(test::mixture(100, 4));
  for (const std::string base : {"ilp", "gauss", "bb"}) {
    MethodOptions c;
    c.set("base", base).set("parts", "1");
    const ObstacleSpace multi = makeGenerator("multi", c)->generateSpace(s, 0.9);
    const ConvexPolygon single = makeGenerator(base)->generate(s, 0.9);
    ASSERT_EQ(multi.size(), 1u) << base;
    EXPECT_EQ(multi.parts()[0].vertices(), single.vertices()) << base;
    // The same through the multi-<base> name.
    MethodOptions one_part;
    one_part.set("parts", "1");
    EXPECT_EQ(makeGenerator("multi-" + base, one_part)->generateSpace(s, 0.9).parts()[0].vertices(),
              single.vertices());
  }
  // One Gaussian lobe: the default (3 parts at most) keeps one part, the base polygon.
  const Samples g(test::gaussian(100, Point2(1, 2), test::correlatedCov(), 8));
  const ObstacleSpace one = makeGenerator("multi")->generateSpace(g, 0.9);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one.parts()[0].vertices(), makeGenerator("ilp")->generate(g, 0.9).vertices());
}

TEST(Multi, SeparatedModesGetOnePartEachAndASmallerSpace) {
  const Samples s(twoLobes(100, 11));
  const PointMatrix truth = twoLobes(50000, 99);
  const GeneratorPtr multi = makeGenerator("multi");
  const ObstacleSpace parts = multi->generateSpace(s, 0.9);
  ASSERT_EQ(parts.size(), 2u);
  const ConvexPolygon single = makeGenerator("ilp")->generate(s, 0.9);
  EXPECT_LT(parts.area(), 0.2 * single.area());
  EXPECT_GT(parts.coverage(truth), 0.8);
  // The plan's levels spend alpha: sum_j w_j a_j = alpha.
  const MultiPlan plan = dynamic_cast<const MultiPartGenerator&>(*multi).plan(s, 0.9);
  double spent = 0.0;
  for (std::size_t j = 0; j < plan.members.size(); ++j)
    spent += plan.levels[j] * static_cast<double>(plan.members[j].size()) / 100.0;
  EXPECT_NEAR(spent, 0.9, 1e-9);
  // The one-polygon interface gets the hull, which holds every part.
  const ConvexPolygon hull = multi->generate(s, 0.9);
  EXPECT_GE(hull.coverage(truth), parts.coverage(truth));
  // Deterministic.
  EXPECT_EQ(multi->generateSpace(s, 0.9).parts()[1].vertices(), parts.parts()[1].vertices());
}

TEST(Multi, RefusesBadSettings) {
  auto with = [](const std::string& key, const std::string& value) {
    MethodOptions c;
    c.set(key, value);
    return c;
  };
  EXPECT_THROW(makeGenerator("multi", with("parts", "0")), InvalidInput);
  EXPECT_THROW(makeGenerator("multi", with("base", "multi")), InvalidInput);
  EXPECT_THROW(makeGenerator("multi", with("base", "nope")), InvalidInput);
  EXPECT_THROW(makeGenerator("multi-nope"), InvalidInput);
  // The base's options go to the base, under "base.": one it does not read names the base.
  const std::string unread = [&] {
    try {
      makeGenerator("multi", with("base.tolerance", "0.01"));
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(unread.find("method ilp does not read the option 'tolerance'"), std::string::npos)
      << unread;
  // multi-<base> and base=<other> contradict each other.
  EXPECT_THROW(makeGenerator("multi-gauss", with("base", "bb")), InvalidInput);
}

TEST(Hotelling, ScalesTheChiSquareEllipseByTheFiniteSampleFactor) {
  const Samples s(test::gaussian(30, Point2(0, 0), test::correlatedCov(), 3));
  for (double alpha : {0.5, 0.9, 0.99}) {
    const double n = 30.0;
    const double r2 = (n + 1) * (n - 1) / n * (std::pow(1 - alpha, -2.0 / (n - 2)) - 1);
    const double chi2 = -2.0 * std::log(1 - alpha);
    const double ratio = makeGenerator("hotelling")->generate(s, alpha).area() /
                         GaussGenerator().generate(s, alpha).area();
    EXPECT_NEAR(ratio, r2 / chi2, 1e-9);
    EXPECT_GT(ratio, 1.0);
  }
  // A fresh Gaussian draw falls inside the T^2 ellipse with probability alpha: its rectangle
  // holds at least that on average over sample sets.
  double covered = 0.0;
  const PointMatrix truth = test::gaussian(20000, Point2(0, 0), test::correlatedCov(), 77);
  for (std::uint64_t k = 0; k < 40; ++k) {
    const Samples sk(test::gaussian(12, Point2(0, 0), test::correlatedCov(), 100 + k));
    covered += makeGenerator("hotelling")->generate(sk, 0.9).coverage(truth) / 40.0;
  }
  EXPECT_GT(covered, 0.9);
}

}  // namespace
}  // namespace obspace
