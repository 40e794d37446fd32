#include <obspace/collision/tubes.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace obspace::collision {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double cross(const Point2& u, const Point2& v) {
  return u.x() * v.y() - u.y() * v.x();
}

// The projection polygon P of tubes.hpp for one tube and one window of common time, by its
// support function: the polygons a (na vertices) and b (nb), blended at fractions f[e] and seen
// from the ego's centre c[e] at the window's two ends e.
struct Projection {
  const Point2* a;
  std::size_t na;
  const Point2* b;
  std::size_t nb;
  double f[2];
  Point2 c[2];

  // The point of P that minimises d.p.
  Point2 lowest(const Point2& d) const {
    auto argmin = [&d](const Point2* p, std::size_t n) {
      std::size_t best = 0;
      double low = d.dot(p[0]);
      for (std::size_t k = 1; k < n; ++k) {
        const double v = d.dot(p[k]);
        if (v < low)
          low = v, best = k;
      }
      return std::make_pair(best, low);
    };
    const auto [ia, ha] = argmin(a, na);
    const auto [ib, hb] = b == a ? std::make_pair(ia, ha) : argmin(b, nb);
    int end = 0;
    double best = kInf;
    for (int e = 0; e < 2; ++e) {
      const double v = (1.0 - f[e]) * ha + f[e] * hb - d.dot(c[e]);
      if (v < best)
        best = v, end = e;
    }
    return (1.0 - f[end]) * a[ia] + f[end] * b[ib] - c[end];
  }
};

// The point of segment [p, q] nearest the origin.
Point2 nearestOnSegment(const Point2& p, const Point2& q) {
  const Point2 e = q - p;
  const double len2 = e.squaredNorm();
  if (len2 <= 0.0)
    return p;
  return p + std::clamp(-p.dot(e) / len2, 0.0, 1.0) * e;
}

// Reduces the simplex (1 to 3 points, the newest last) to the face nearest the origin; returns
// that nearest point, or nullopt-like flag inside = true when a triangle holds the origin.
Point2 reduce(Point2* w, int& n, bool& inside) {
  inside = false;
  if (n == 1)
    return w[0];
  if (n == 2) {
    const Point2 e = w[1] - w[0];
    const double t = e.squaredNorm() > 0.0 ? -w[0].dot(e) / e.squaredNorm() : 0.0;
    if (t <= 0.0) {
      n = 1;
      return w[0];
    }
    if (t >= 1.0) {
      w[0] = w[1], n = 1;
      return w[0];
    }
    return w[0] + t * e;
  }
  const double area = cross(w[1] - w[0], w[2] - w[0]);
  if (area != 0.0) {
    const double s0 = cross(w[1], w[2]) / area, s1 = cross(w[2], w[0]) / area,
                 s2 = cross(w[0], w[1]) / area;
    if (s0 >= 0.0 && s1 >= 0.0 && s2 >= 0.0) {
      inside = true;
      return Point2::Zero();
    }
  }
  // The nearest of the three edges; keep its two ends.
  int keep_i = 0, keep_j = 1;
  Point2 best = nearestOnSegment(w[0], w[1]);
  for (const auto& [i, j] : {std::pair{1, 2}, std::pair{0, 2}}) {
    const Point2 v = nearestOnSegment(w[i], w[j]);
    if (v.squaredNorm() < best.squaredNorm())
      best = v, keep_i = i, keep_j = j;
  }
  const Point2 wi = w[keep_i], wj = w[keep_j];
  w[0] = wi, w[1] = wj, n = 2;
  return reduce(w, n, inside);
}

// True if P (the projection) comes within r of the origin: 2-D GJK with the early exits of
// tubes.hpp (contact proved, clearance proved, or undecided counted as contact).
bool withinRadius(const Projection& proj, double r) {
  const double r2 = r * r;
  Point2 w[3];
  int n = 1;
  w[0] = (1.0 - proj.f[0]) * proj.a[0] + proj.f[0] * proj.b[0] - proj.c[0];
  Point2 v = w[0];
  for (int iteration = 0; iteration < 64; ++iteration) {
    const double vv = v.squaredNorm();
    if (vv <= r2)
      return true;  // a point of P within r
    const Point2 p = proj.lowest(v);
    const double vp = v.dot(p);
    // Every point of P has v.q >= vp: P keeps a distance of at least vp / |v| from the origin.
    if (vp > 0.0 && vp * vp > r2 * vv * (1.0 + 1e-12) + 1e-18)
      return false;
    if (vv - vp <= 1e-12 * vv)
      return true;  // converged within rounding of the radius: undecided counts as contact
    w[n++] = p;
    bool inside = false;
    v = reduce(w, n, inside);
    if (inside)
      return true;
  }
  return true;
}

// The common time [s0, s1] of a tube over [t0, t1] and the motion from (pa, ta) to (pb, tb), with
// the ego's centre at its ends; none when they share no time.
struct Window {
  double s0, s1;
  Point2 c0, c1;
};
std::optional<Window> commonTime(double t0, double t1, const Point2& pa, double ta,
                                 const Point2& pb, double tb) {
  const double s0 = std::max(ta, t0), s1 = std::min(tb, t1);
  if (s0 > s1)
    return std::nullopt;
  auto centre = [&](double s) {
    return tb > ta ? Point2(pa + (s - ta) / (tb - ta) * (pb - pa)) : pa;
  };
  return Window{s0, s1, centre(s0), centre(s1)};
}

// The exact check of one tube (vertex arrays a, b over [t0, t1]) against the disc of radius r
// during their common time w.
bool contact(const Point2* a, std::size_t na, const Point2* b, std::size_t nb, double t0, double t1,
             const Window& w, double r) {
  const bool moving = std::isfinite(t0) && std::isfinite(t1);
  auto blend = [&](double s) { return moving ? std::clamp((s - t0) / (t1 - t0), 0.0, 1.0) : 0.0; };
  const Projection proj{a, na, b, nb, {blend(w.s0), blend(w.s1)}, {w.c0, w.c1}};
  return withinRadius(proj, r);
}

void requireTube(const TubeSpec& t) {
  if (t.a.size() == 0 || t.b.size() == 0)
    throw InvalidInput("tube: empty polygon");
  if (!(t.t1 > t.t0))
    throw InvalidInput("tube: its end time must follow its start time");
  for (const ConvexPolygon* p : {&t.a, &t.b}) {
    for (const Point2& v : p->vertices()) {
      if (!v.allFinite())
        throw InvalidInput("tube: non-finite vertex");
    }
  }
}

}  // namespace

TubeSpec TubeSpec::fixed(const ConvexPolygon& part) {
  return {part, part, -kInf, kInf};
}

bool segmentTouchesTube(const TubeSpec& t, const Point2& pa, double ta, const Point2& pb, double tb,
                        double r) {
  requireTube(t);
  if (!(tb >= ta) || !(r >= 0.0))
    throw InvalidInput("tube check needs tb >= ta and r >= 0");
  const std::vector<Point2>& a = t.a.vertices();
  const std::vector<Point2>& b = t.b.vertices();
  const std::optional<Window> w = commonTime(t.t0, t.t1, pa, ta, pb, tb);
  return w && contact(a.data(), a.size(), b.data(), b.size(), t.t0, t.t1, *w, r);
}

TubeSet::TubeSet(const std::vector<TubeSpec>& tubes, double horizon, std::size_t buckets)
    : buckets_(std::max<std::size_t>(buckets, 1)),
      width_(horizon / static_cast<double>(std::max<std::size_t>(buckets, 1))) {
  if (!(horizon > 0.0) || !std::isfinite(horizon))
    throw InvalidInput("tube set: horizon must be > 0");
  std::vector<detail::BoxGrid::Item> fixed;
  std::vector<std::vector<detail::BoxGrid::Item>> in_bucket(buckets_.size());
  for (const TubeSpec& t : tubes) {
    requireTube(t);
    Tube tube{};
    tube.t0 = t.t0, tube.t1 = t.t1;
    tube.a = static_cast<std::uint32_t>(vertices_.size());
    tube.na = static_cast<std::uint32_t>(t.a.size());
    vertices_.insert(vertices_.end(), t.a.vertices().begin(), t.a.vertices().end());
    const bool is_fixed = !std::isfinite(t.t0) || !std::isfinite(t.t1);
    tube.b = is_fixed ? tube.a : static_cast<std::uint32_t>(vertices_.size());
    tube.nb = is_fixed ? tube.na : static_cast<std::uint32_t>(t.b.size());
    if (!is_fixed)
      vertices_.insert(vertices_.end(), t.b.vertices().begin(), t.b.vertices().end());
    Point2 lo = t.a.vertices().front(), hi = lo;
    for (std::uint32_t k = tube.a; k < tube.b + tube.nb; ++k) {
      lo = lo.cwiseMin(vertices_[k]);
      hi = hi.cwiseMax(vertices_[k]);
    }
    const auto id = static_cast<std::uint32_t>(tubes_.size());
    tube.bucket0 = is_fixed ? 0 : static_cast<std::uint32_t>(bucketOf(t.t0));
    tube.box = {lo.x(), lo.y(), hi.x(), hi.y()};
    tubes_.push_back(tube);
    const detail::BoxGrid::Item item{tube.box, t.t0, t.t1, id};
    if (is_fixed) {
      fixed.push_back(item);
      continue;
    }
    for (std::size_t k = tube.bucket0; k <= bucketBelow(t.t1); ++k)
      in_bucket[k].push_back(item);
  }
  fixed_ = detail::BoxGrid(fixed);
  for (std::size_t k = 0; k < buckets_.size(); ++k)
    buckets_[k] = detail::BoxGrid(in_bucket[k]);
}

std::size_t TubeSet::memoryBytes() const {
  std::size_t bytes = sizeof(*this) + vertices_.capacity() * sizeof(Point2) +
                      tubes_.capacity() * sizeof(Tube) + fixed_.memoryBytes() +
                      buckets_.capacity() * sizeof(detail::BoxGrid);
  for (const detail::BoxGrid& g : buckets_)
    bytes += g.memoryBytes();
  return bytes;
}

std::size_t TubeSet::bucketOf(double t) const {
  return clampBucket(std::floor(t / width_));
}

std::size_t TubeSet::bucketBelow(double t) const {
  return clampBucket(std::ceil(t / width_) - 1.0);
}

std::size_t TubeSet::clampBucket(double k) const {
  if (!(k > 0.0))
    return 0;  // also NaN
  return std::min(buckets_.size() - 1, static_cast<std::size_t>(std::min(k, 1e18)));
}

bool TubeSet::touches(std::uint32_t id, const Point2& pa, double ta, const Point2& pb, double tb,
                      double r) const {
  const Tube& t = tubes_[id];
  const std::optional<Window> w = commonTime(t.t0, t.t1, pa, ta, pb, tb);
  if (!w)
    return false;
  // The centre's box over the common time, grown by r, against the tube's box.
  const Point2 lo = w->c0.cwiseMin(w->c1).array() - r, hi = w->c0.cwiseMax(w->c1).array() + r;
  if (!t.box.meets({lo.x(), lo.y(), hi.x(), hi.y()}))
    return false;
  const Point2* v = vertices_.data();
  return contact(v + t.a, t.na, v + t.b, t.nb, t.t0, t.t1, *w, r);
}

template <class Visit>
bool TubeSet::anyNear(const Point2& lo, const Point2& hi, double ta, double tb,
                      Visit&& visit) const {
  const detail::Box query{lo.x(), lo.y(), hi.x(), hi.y()};
  if (fixed_.any(query, visit))
    return true;
  const std::size_t first = bucketBelow(ta), last = bucketOf(tb);
  for (std::size_t k = first; k <= last; ++k) {
    const bool found = buckets_[k].any(query, ta, tb, [&](std::uint32_t id) {
      const Tube& t = tubes_[id];
      // Each tube once: in the bucket where the common time starts.
      return k == std::max<std::size_t>(first, t.bucket0) && ta <= t.t1 && tb >= t.t0 && visit(id);
    });
    if (found)
      return true;
  }
  return false;
}

bool TubeSet::hits(const Point2& pa, double ta, const Point2& pb, double tb, double r) const {
  const Point2 lo = pa.cwiseMin(pb).array() - r, hi = pa.cwiseMax(pb).array() + r;
  return anyNear(lo, hi, ta, tb, [&](std::uint32_t id) { return touches(id, pa, ta, pb, tb, r); });
}

bool TubeSet::hitsChain(const std::vector<Point2>& points, const std::vector<double>& times,
                        const std::vector<double>& margins, double r) const {
  const std::size_t n = margins.size();
  if (points.size() != n + 1 || times.size() != n + 1)
    throw InvalidInput("tube chain: one margin per piece, one point and time per end");
  if (n == 0)
    return false;
  double grow = r;
  Point2 lo = points[0], hi = points[0];
  for (std::size_t k = 0; k < n; ++k) {
    grow = std::max(grow, r + margins[k]);
    lo = lo.cwiseMin(points[k + 1]);
    hi = hi.cwiseMax(points[k + 1]);
  }
  lo.array() -= grow;
  hi.array() += grow;
  // The tubes near the whole chain, found once; then each piece against them.
  std::vector<std::uint32_t> near;
  anyNear(lo, hi, times.front(), times.back(), [&near](std::uint32_t id) {
    near.push_back(id);
    return false;
  });
  for (std::size_t k = 0; k < n; ++k) {
    for (const std::uint32_t id : near) {
      if (touches(id, points[k], times[k], points[k + 1], times[k + 1], r + margins[k]))
        return true;
    }
  }
  return false;
}

}  // namespace obspace::collision
