// The exact space-time check (tubes.hpp) against references: the true minimum distance over time
// (a convex function of time, minimised by golden-section search), dense sampling of the motion
// (soundness: no accepted motion touches), FCL's hull and circumscribed prism (the check before
// tubes.hpp: everything the new check rejects it rejected too), and a brute-force scan of the
// indexed set.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <fcl/fcl.h>

#include <obspace/collision/spacetime.hpp>
#include <obspace/collision/tubes.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "../planning/collision/src/shapes.hpp"

namespace obspace::collision {
namespace {

// A random convex polygon of 3 to 9 vertices about c with radius up to size.
ConvexPolygon randomPolygon(std::mt19937_64& rng, const Point2& c, double size) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Point2> pts;
  const int n = 3 + static_cast<int>(u(rng) * 7);
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * std::numbers::pi * u(rng), r = size * (0.3 + 0.7 * u(rng));
    pts.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  return ConvexPolygon::convexHull(pts);
}

struct Motion {
  Point2 a, b;
  double ta, tb;
  Point2 at(double t) const { return tb > ta ? Point2(a + (t - ta) / (tb - ta) * (b - a)) : a; }
};

// Distance from q to the convex hull of points (0 inside), by a plain monotone chain and the
// edges' distances: an implementation independent of ConvexPolygon and of tubes.cpp.
double hullDistance(std::vector<Point2> pts, const Point2& q) {
  std::sort(pts.begin(), pts.end(), [](const Point2& a, const Point2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Point2& o, const Point2& a, const Point2& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Point2> h;
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t base = h.size();
    for (const Point2& p : pts) {
      while (h.size() >= base + 2 && cross(h[h.size() - 2], h.back(), p) <= 0.0)
        h.pop_back();
      h.push_back(p);
    }
    h.pop_back();
    std::reverse(pts.begin(), pts.end());
  }
  auto segment = [&q](const Point2& a, const Point2& b) {
    const Point2 e = b - a;
    const double t =
        e.squaredNorm() > 0.0 ? std::clamp((q - a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
    return (a + t * e - q).norm();
  };
  if (h.size() == 1)
    return (h[0] - q).norm();
  bool inside = h.size() >= 3;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < h.size(); ++k) {
    const Point2& a = h[k];
    const Point2& b = h[(k + 1) % h.size()];
    inside = inside && cross(a, b, q) >= 0.0;
    best = std::min(best, segment(a, b));
  }
  return inside ? 0.0 : best;
}

// The planar distance from the moving centre to the tube's cross-section at time t.
double gap(const TubeSpec& tube, const Motion& m, double t) {
  const double f =
      std::isfinite(tube.t0) ? std::clamp((t - tube.t0) / (tube.t1 - tube.t0), 0.0, 1.0) : 0.0;
  std::vector<Point2> blend;
  for (const Point2& p : tube.a.vertices()) {
    for (const Point2& q : tube.b.vertices())
      blend.push_back((1.0 - f) * p + f * q);
  }
  return hullDistance(std::move(blend), m.at(t));
}

// The least distance over the common time (golden-section search: the distance is convex in t).
double leastGap(const TubeSpec& tube, const Motion& m) {
  double lo = std::max(m.ta, tube.t0), hi = std::min(m.tb, tube.t1);
  if (lo > hi)
    return std::numeric_limits<double>::infinity();
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int k = 0; k < 200 && hi - lo > 1e-13 * (1.0 + std::abs(hi)); ++k) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (gap(tube, m, x1) <= gap(tube, m, x2))
      hi = x2;
    else
      lo = x1;
  }
  return std::min({gap(tube, m, lo), gap(tube, m, hi), gap(tube, m, std::max(m.ta, tube.t0)),
                   gap(tube, m, std::min(m.tb, tube.t1))});
}

TubeSpec randomTube(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double t0 = 5.0 * (1.0 + u(rng)), t1 = t0 + 0.5 + 3.0 * (1.0 + u(rng));
  const Point2 c0(20.0 * u(rng), 20.0 * u(rng));
  const Point2 c1 = c0 + Point2(15.0 * u(rng), 15.0 * u(rng));
  return {randomPolygon(rng, c0, 3.0 + 6.0 * (1.0 + u(rng))),
          randomPolygon(rng, c1, 3.0 + 6.0 * (1.0 + u(rng))), t0, t1};
}

Motion randomMotion(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double ta = 6.0 * (1.0 + u(rng)), tb = ta + 8.0 * (1.0 + u(rng));
  return {Point2(25.0 * u(rng), 25.0 * u(rng)), Point2(25.0 * u(rng), 25.0 * u(rng)), ta, tb};
}

// Exact: the check's answer is the true one wherever the least distance is not within 1e-6 m of
// the radius (there the two answers differ only by rounding).
TEST(Tubes, TheCheckIsTheTrueLeastDistanceAgainstTheRadius) {
  std::mt19937_64 rng(11);
  int touching = 0, clear = 0;
  for (int n = 0; n < 4000; ++n) {
    TubeSpec tube = randomTube(rng);
    if (n % 5 == 0)
      tube = TubeSpec::fixed(tube.a);
    Motion m = randomMotion(rng);
    if (n % 7 == 0)
      m.tb = m.ta, m.b = m.a;  // one instant
    const double r = 0.5 + 4.0 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    const double least = leastGap(tube, m);
    if (std::abs(least - r) < 1e-6)
      continue;
    const bool hit = segmentTouchesTube(tube, m.a, m.ta, m.b, m.tb, r);
    EXPECT_EQ(hit, least < r) << "case " << n << ": least distance " << least << ", r " << r;
    (hit ? touching : clear)++;
  }
  EXPECT_GT(touching, 400);  // both answers are exercised
  EXPECT_GT(clear, 400);
}

// Sound: no accepted motion comes within the radius at any of 2,000 instants along it, the
// motions aimed close past the tubes (so many pass within a few per cent of the radius).
TEST(Tubes, NoAcceptedMotionTouchesWhenSampledDensely) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int accepted = 0;
  for (int n = 0; n < 1500; ++n) {
    const TubeSpec tube = randomTube(rng);
    Motion m = randomMotion(rng);
    const double mid = 0.5 * (tube.t0 + tube.t1);
    m.ta = mid - 2.0, m.tb = mid + 2.0;
    const double least = leastGap(tube, m);
    if (!std::isfinite(least))
      continue;
    const double r = std::max(0.05, least * (1.0 + 0.03 * u(rng)));  // within 3% of contact
    if (segmentTouchesTube(tube, m.a, m.ta, m.b, m.tb, r))
      continue;
    ++accepted;
    for (int k = 0; k <= 2000; ++k) {
      const double t = m.ta + (m.tb - m.ta) * k / 2000.0;
      if (t < tube.t0 || t > tube.t1)
        continue;
      ASSERT_GT(gap(tube, m, t), r) << "case " << n << " touches at t = " << t;
    }
  }
  EXPECT_GT(accepted, 300);
}

// Never less conservative than the FCL check it replaced for the same tube (the convex hull of
// the two slices) beyond the disc itself: where FCL's circumscribed 16-gon prism misses the
// tube, so does the exact disc; where they differ, the motion passes between the disc and the
// 16-gon (least distance in [r, r / cos(pi / 16)]).
TEST(Tubes, RejectsEverythingTheCircumscribedPrismCheckRejectedButTheBandAroundTheDisc) {
  std::mt19937_64 rng(13);
  int flips = 0, compared = 0;
  const double band = 1.0 / std::cos(std::numbers::pi / detail::kDiscSides);
  for (int n = 0; n < 1500; ++n) {
    const TubeSpec tube = randomTube(rng);
    Motion m = randomMotion(rng);
    m.ta = std::max(m.ta, tube.t0 + 1e-3);
    m.tb = std::min(std::max(m.tb, m.ta + 0.5), tube.t1 - 1e-3);
    if (!(m.tb > m.ta))
      continue;
    const double r = 1.0 + 3.0 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    const auto hull = makeSliceHull(tube.a, tube.t0, tube.b, tube.t1);
    fcl::CollisionObjectd obstacle(hull);
    fcl::CollisionObjectd swept(detail::makeSweptDisc(m.a, m.ta, m.b, m.tb, r));
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    const bool fcl_hit = fcl::collide(&obstacle, &swept, request, result) > 0;
    const bool hit = segmentTouchesTube(tube, m.a, m.ta, m.b, m.tb, r);
    const double least = leastGap(tube, m);
    ++compared;
    if (hit && !fcl_hit) {
      EXPECT_LT(std::abs(least - r), 1e-6 * r) << "case " << n << ": only the new check hits";
    }
    if (!hit && fcl_hit) {
      ++flips;
      EXPECT_GE(least, r) << "case " << n;
      EXPECT_LE(least, r * band * (1.0 + 1e-6)) << "case " << n;
    }
  }
  EXPECT_GT(compared, 1000);
}

// The index finds exactly what a scan of every tube finds: random fields of moving and static
// tubes, several buckets, queries that start before 0 and end after the horizon.
TEST(Tubes, TheIndexedSetAnswersAsAScanOfEveryTube) {
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int field = 0; field < 20; ++field) {
    std::vector<TubeSpec> tubes;
    for (int k = 0; k < 30; ++k) {
      TubeSpec t = randomTube(rng);
      tubes.push_back(k % 6 == 0 ? TubeSpec::fixed(t.a) : t);
    }
    const TubeSet set(tubes, 20.0, 1 + static_cast<std::size_t>(field));
    EXPECT_EQ(set.size(), tubes.size());
    for (int q = 0; q < 300; ++q) {
      Motion m = randomMotion(rng);
      m.ta -= 3.0, m.tb += 6.0 * (1.0 + u(rng));
      const double r = 0.3 + 2.0 * (1.0 + u(rng));
      bool scan = false;
      for (const TubeSpec& t : tubes)
        scan = scan || segmentTouchesTube(t, m.a, m.ta, m.b, m.tb, r);
      ASSERT_EQ(set.hits(m.a, m.ta, m.b, m.tb, r), scan) << "field " << field << " query " << q;
      // A chain of three pieces with margins: as its pieces one by one.
      const std::vector<Point2> points{m.a, m.a + Point2(4.0 * u(rng), 4.0 * u(rng)),
                                       m.b + Point2(2.0 * u(rng), 0.0), m.b};
      const double dt = (m.tb - m.ta) / 3.0;
      const std::vector<double> times{m.ta, m.ta + dt, m.ta + 2.0 * dt, m.tb};
      const std::vector<double> margins{0.0, 0.5 * (1.0 + u(rng)), 0.1};
      bool pieces = false;
      for (int k = 0; k < 3; ++k)
        pieces =
            pieces || set.hits(points[k], times[k], points[k + 1], times[k + 1], r + margins[k]);
      ASSERT_EQ(set.hitsChain(points, times, margins, r), pieces) << "field " << field;
    }
  }
}

// The same at airspace scale (issue 24): 1 to 20,000 obstacles in a world scaled to keep their
// density, each a static part or moving over four slices (three tubes), with the grids' cells
// (one obstacle each) far smaller than the world; queries short, long, and longer than the world.
TEST(Tubes, TheGridsAnswerAsAScanOfEveryTubeAtScale) {
  std::mt19937_64 rng(15);
  for (int n : {1, 20, 2000, 20000}) {
    const double side = 200.0 * std::sqrt(n / 20.0), horizon = 30.0;
    std::uniform_real_distribution<double> pos(0.0, side), u(-1.0, 1.0);
    std::vector<TubeSpec> tubes;
    for (int k = 0; k < n; ++k) {
      const Point2 c(pos(rng), pos(rng));
      if (k % 3 == 0) {
        tubes.push_back(TubeSpec::fixed(randomPolygon(rng, c, 4.0)));
        continue;
      }
      const Point2 v(3.0 * u(rng), 3.0 * u(rng));  // m/s
      ConvexPolygon at = randomPolygon(rng, c, 4.0);
      for (int s = 0; s < 3; ++s) {
        const ConvexPolygon next = randomPolygon(rng, c + 10.0 * (s + 1) * v, 4.0 + s);
        tubes.push_back({at, next, 10.0 * s, 10.0 * (s + 1)});
        at = next;
      }
    }
    const TubeSet set(tubes, horizon, 6);
    EXPECT_LE(set.memoryBytes(), 2048u * tubes.size()) << n;
    const int queries = n >= 20000 ? 150 : 600;
    int blocked = 0;
    for (int q = 0; q < queries; ++q) {
      const Point2 a(pos(rng), pos(rng));
      const double reach = q % 10 == 0 ? side : (q % 3 == 0 ? 0.0 : 60.0);
      const Point2 b = a + reach * Point2(u(rng), u(rng));
      const double ta = horizon * (0.5 + 0.6 * u(rng)), tb = ta + (q % 4 == 0 ? 0.0 : 8.0);
      const double r = 3.0;
      bool scan = false;
      for (const TubeSpec& t : tubes)
        scan = scan || segmentTouchesTube(t, a, ta, b, tb, r);
      blocked += scan;
      ASSERT_EQ(set.hits(a, ta, b, tb, r), scan) << n << " obstacles, query " << q;
      if (q % 5 == 0) {
        const Point2 mid = 0.5 * (a + b) + Point2(5.0 * u(rng), 5.0 * u(rng));
        const std::vector<Point2> points{a, mid, b};
        const std::vector<double> times{ta, ta + 0.5 * (tb - ta) + 1e-3, tb + 2e-3};
        const std::vector<double> margins{0.0, 1.0};
        const bool pieces = set.hits(a, times[0], mid, times[1], r) ||
                            set.hits(mid, times[1], b, times[2], r + 1.0);
        ASSERT_EQ(set.hitsChain(points, times, margins, r), pieces) << n << " query " << q;
      }
    }
    if (n >= 20) {  // both answers occur, so the comparison can fail
      EXPECT_GT(blocked, 0) << n;
      EXPECT_LT(blocked, queries) << n;
    }
  }
}

TEST(Tubes, BadTubesAndQueriesAreRefused) {
  const ConvexPolygon p = ConvexPolygon::parallelogram(Point2(0, 0), Point2(1, 0), Point2(0, 1));
  EXPECT_THROW(TubeSet({{p, p, 2.0, 1.0}}, 10.0, 4), InvalidInput);
  EXPECT_THROW(TubeSet({{p, p, 0.0, 1.0}}, 0.0, 4), InvalidInput);
  const TubeSpec t{p, p, 0.0, 1.0};
  EXPECT_THROW(segmentTouchesTube(t, Point2(0, 0), 1.0, Point2(0, 0), 0.5, 1.0), InvalidInput);
  EXPECT_THROW(segmentTouchesTube(t, Point2(0, 0), 0.0, Point2(0, 0), 0.5, -1.0), InvalidInput);
}

}  // namespace
}  // namespace obspace::collision
