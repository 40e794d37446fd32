// Numeric extremes for every generator (docs/reliability.md): coordinates offset by 1e6 m, spreads
// of 1e-6 m and 1e4 m, anisotropy 1e4 : 1, many exact duplicates among distinct points, alpha 0.5
// and 0.999. Each gives a valid space whose coverage of the samples is within the method's
// contract, or a clear InvalidInput; where a method is equivariant (every classical one is, to
// translation and scale) the space moves and scales with the samples.

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <obspace/learned/nn.hpp>

#include "learned_runtime.hpp"
#include "test_util.hpp"

namespace obspace {
namespace {

// Every registered generator (nn with the shipped sensor family model, which serves 30-200
// samples: the sets here have 150).
std::vector<std::string> allMethods() {
  return test::generators().names();
}

MethodOptions config() {
  MethodOptions c;
  c.context["family"] = "sensor";
  return c;
}

PointMatrix base() {
  Eigen::Matrix2d cov;
  cov << 4.0, 1.2, 1.2, 1.0;
  return test::gaussian(150, Point2(0.0, 0.0), cov, 5);
}

double sampleCoverage(const ObstacleSpace& s, const PointMatrix& p) {
  int in = 0;
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    in += s.contains(p.row(i).transpose()) ? 1 : 0;
  return static_cast<double>(in) / static_cast<double>(p.rows());
}

void expectValid(const ObstacleSpace& s, const std::string& what) {
  for (const ConvexPolygon& part : s.parts()) {
    EXPECT_TRUE(std::isfinite(part.area()) && part.area() > 0.0) << what;
    for (const Point2& v : part.vertices())
      EXPECT_TRUE(v.allFinite()) << what;
  }
}

// The space, or nullopt when refused with InvalidInput (which must say something).
std::optional<ObstacleSpace> attempt(const Generator& g, const PointMatrix& p, double alpha,
                                     const std::string& what) {
  try {
    ObstacleSpace s = g.generateSpace(Samples(p), alpha);
    expectValid(s, what);
    return s;
  } catch (const InvalidInput& e) {
    EXPECT_GT(std::string(e.what()).size(), 10u) << what;
    return std::nullopt;
  }
}

// The coverage contract on the samples themselves: every method aims its region at alpha of the
// distribution (bb: of the KDE's mass, gauss: of a fitted Gaussian, tolerance: with confidence),
// so on 150 samples the share inside stays within 0.1 below alpha (and reaches at most 1).
void expectCoverage(const ObstacleSpace& s, const PointMatrix& p, double alpha,
                    const std::string& what) {
  EXPECT_GE(sampleCoverage(s, p), alpha - 0.1) << what;
}

TEST(Extremes, OffsetsOf1e6MetresMoveTheSpaceWithTheSamples) {
  const PointMatrix p = base();
  const Point2 offset(1e6, -1e6);
  const PointMatrix q = p.rowwise() + offset.transpose();
  for (const std::string& m : allMethods()) {
    const GeneratorPtr g = test::generators().make(m, config());
    const auto a = attempt(*g, p, 0.9, m), b = attempt(*g, q, 0.9, m + " at 1e6 m");
    ASSERT_TRUE(a && b) << m << ": refused a plain Gaussian set";
    EXPECT_NEAR(b->area() / a->area(), 1.0, 0.01) << m;
    EXPECT_NEAR(sampleCoverage(*b, q), sampleCoverage(*a, p), 2.0 / 150.0) << m;
    expectCoverage(*b, q, 0.9, m + " at 1e6 m");
  }
}

TEST(Extremes, SpreadsOf1e6And1e4MetresScaleTheSpace) {
  const PointMatrix p = base();
  for (const std::string& m : allMethods()) {
    const bool learned = m.find("nn") != std::string::npos;
    MethodOptions unchecked = config();  // nn without its fit check: the raw contract below
    if (learned)
      unchecked.set(m == "nn" ? "fit_check" : "base.fit_check", "off");
    const GeneratorPtr g = test::generators().make(m, config()),
                       raw = test::generators().make(m, unchecked);
    const auto a = attempt(*g, p, 0.9, m);
    ASSERT_TRUE(a) << m;
    for (const double k : {1e-6, 1e4}) {
      const std::string what = m + " spread x" + std::to_string(k);
      const PointMatrix q = p * k;
      if (learned) {
        // nn takes the set's absolute spread as an input (the family's prior on size), so far
        // outside the spreads it was trained on its coverage is not promised (docs/learning.md,
        // robustness). With its fit check (the default) a space holding far less of its samples
        // than on its family is refused, never returned; without it, the contract is a valid
        // space around the samples' mean, of a size that follows the spread.
        try {
          const ObstacleSpace checked = g->generateSpace(Samples(q), 0.9);
          expectValid(checked, what);
          EXPECT_GE(sampleCoverage(checked, q), 0.9 - kFitMargin - 0.1) << what;
        } catch (const ModelMismatch& e) {
          EXPECT_NE(std::string(e.what()).find("does not fit these samples"), std::string::npos);
        }
        const auto b = attempt(*raw, q, 0.9, what);
        ASSERT_TRUE(b) << what << ": refused without the fit check";
        EXPECT_TRUE(b->contains(Samples(q).mean())) << what;
        EXPECT_GT(b->area() / (a->area() * k * k), 0.2) << what;
        EXPECT_LT(b->area() / (a->area() * k * k), 5.0) << what;
      } else {
        const auto b = attempt(*g, q, 0.9, what);
        ASSERT_TRUE(b) << what << ": refused";
        expectCoverage(*b, q, 0.9, what);
        EXPECT_NEAR(b->area() / (a->area() * k * k), 1.0, 0.01) << what;  // scale-equivariant
      }
    }
  }
}

TEST(Extremes, AnisotropyOf1e4ToOneGivesAThinValidSpace) {
  PointMatrix p = base();
  p.col(0) *= 1e2;
  p.col(1) *= 1e-2;
  const double t = 0.5;  // and rotated, so no method sees it axis-aligned
  Eigen::Matrix2d r;
  r << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
  const PointMatrix q = p * r.transpose();
  for (const std::string& m : allMethods()) {
    const GeneratorPtr g = test::generators().make(m, config());
    if (const auto s = attempt(*g, q, 0.9, m + " anisotropic"))
      expectCoverage(*s, q, 0.9, m + " anisotropic");
  }
}

TEST(Extremes, ManyExactDuplicatesAmongDistinctPoints) {
  PointMatrix p = base();
  for (Eigen::Index i = 1; i < p.rows(); i += 2)
    p.row(i) = p.row(0);  // half the set is one repeated point
  for (const std::string& m : allMethods()) {
    const GeneratorPtr g = test::generators().make(m, config());
    if (const auto s = attempt(*g, p, 0.9, m + " duplicates"))
      expectCoverage(*s, p, 0.9, m + " duplicates");
  }
}

TEST(Extremes, AlphaOfOneHalfAndOf0999) {
  const PointMatrix p = base();
  for (const std::string& m : allMethods()) {
    const GeneratorPtr g = test::generators().make(m, config());
    std::optional<ObstacleSpace> lo, hi;
    for (const double alpha : {0.5, 0.999}) {
      const std::string what = m + " alpha " + std::to_string(alpha);
      auto s = attempt(*g, p, alpha, what);
      if (!s)
        continue;
      expectCoverage(*s, p, alpha, what);
      (alpha < 0.9 ? lo : hi) = std::move(s);
    }
    if (lo && hi) {
      EXPECT_LT(lo->area(), hi->area()) << m << ": alpha 0.5 must need less area than 0.999";
    }
  }
}

}  // namespace
}  // namespace obspace
