#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/obstacle_space/space.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "planar.hpp"

namespace obspace {
namespace {

using detail::cross;
using detail::shoelace;

/// Clips the convex (possibly degenerate) polygon `subject` by the convex counter-clockwise
/// polygon `clip` (Sutherland-Hodgman: one half-plane per clip edge).
std::vector<Point2> clipConvex(std::vector<Point2> subject, const std::vector<Point2>& clip) {
  std::vector<Point2> out;
  for (std::size_t e = 0; e < clip.size() && subject.size() >= 3; ++e) {
    const Point2& a = clip[e];
    const Point2 d = clip[(e + 1) % clip.size()] - a;
    auto side = [&](const Point2& p) { return cross(d, p - a); };  // >= 0: inside (left)
    out.clear();
    for (std::size_t k = 0; k < subject.size(); ++k) {
      const Point2& p = subject[k];
      const Point2& q = subject[(k + 1) % subject.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0.0)
        out.push_back(p);
      if ((sp >= 0.0) != (sq >= 0.0))
        out.push_back(p + (sp / (sp - sq)) * (q - p));
    }
    subject.swap(out);
  }
  return subject.size() >= 3 ? subject : std::vector<Point2>{};
}

template <class Space>
double bisectScale(const Space& space, const PointMatrix& points, double target, double lo,
                   double hi) {
  if (space.scaled(hi).coverage(points) <= target)
    return hi;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (space.scaled(mid).coverage(points) > target ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

ObstacleSpace::ObstacleSpace(ConvexPolygon polygon) : parts_{std::move(polygon)} {}

ObstacleSpace::ObstacleSpace(std::vector<ConvexPolygon> parts) : parts_(std::move(parts)) {
  if (parts_.empty())
    throw InvalidInput("an obstacle space needs at least one part");
}

double ObstacleSpace::area() const {
  if (parts_.size() == 1)
    return parts_.front().area();
  // Inclusion-exclusion: sum over non-empty subsets S of (-1)^(|S|+1) area(intersection of S),
  // enumerated depth-first with the running intersection, so an empty one prunes its supersets.
  double total = 0.0;
  std::function<void(std::size_t, const std::vector<Point2>&, int)> visit =
      [&](std::size_t next, const std::vector<Point2>& common, int depth) {
        for (std::size_t j = next; j < parts_.size(); ++j) {
          const std::vector<Point2> inter =
              depth == 0 ? parts_[j].vertices() : clipConvex(common, parts_[j].vertices());
          const double a = inter.empty() ? 0.0 : shoelace(inter);
          if (!(a > 0.0))
            continue;
          total += (depth % 2 == 0 ? a : -a);
          visit(j + 1, inter, depth + 1);
        }
      };
  visit(0, {}, 0);
  return total;
}

bool ObstacleSpace::contains(const Point2& p) const {
  return std::any_of(parts_.begin(), parts_.end(),
                     [&](const ConvexPolygon& part) { return part.contains(p); });
}

double ObstacleSpace::distance(const Point2& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const ConvexPolygon& part : parts_)
    best = std::min(best, part.distance(p));
  return best;
}

Eigen::Index ObstacleSpace::countInside(const PointMatrix& points) const {
  if (parts_.size() == 1)
    return parts_.front().countInside(points);
  std::vector<unsigned char> inside(static_cast<std::size_t>(points.rows()), 0);
  for (const ConvexPolygon& part : parts_)
    part.markInside(points, inside);
  return static_cast<Eigen::Index>(std::count(inside.begin(), inside.end(), 1));
}

double ObstacleSpace::coverage(const PointMatrix& points) const {
  if (points.rows() == 0)
    return 0.0;
  return static_cast<double>(countInside(points)) / static_cast<double>(points.rows());
}

ObstacleSpace ObstacleSpace::scaled(double s) const {
  std::vector<ConvexPolygon> out;
  out.reserve(parts_.size());
  for (const ConvexPolygon& part : parts_)
    out.push_back(part.scaled(s));
  return ObstacleSpace(std::move(out));
}

double ObstacleSpace::gauge(const Point2& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const ConvexPolygon& part : parts_)
    best = std::min(best, obspace::gauge(part, p));
  return best;
}

ConvexPolygon ObstacleSpace::hull() const {
  if (parts_.size() == 1)
    return parts_.front();
  std::vector<Point2> all;
  for (const ConvexPolygon& part : parts_)
    all.insert(all.end(), part.vertices().begin(), part.vertices().end());
  return ConvexPolygon::convexHull(all);
}

double intersectionArea(const ConvexPolygon& a, const ConvexPolygon& b) {
  const std::vector<Point2> inter = clipConvex(a.vertices(), b.vertices());
  return inter.empty() ? 0.0 : std::max(0.0, shoelace(inter));
}

double coverageScale(const ConvexPolygon& polygon, const PointMatrix& points, double target,
                     double lo, double hi) {
  return bisectScale(polygon, points, target, lo, hi);
}

double coverageScale(const ObstacleSpace& space, const PointMatrix& points, double target,
                     double lo, double hi) {
  return bisectScale(space, points, target, lo, hi);
}

}  // namespace obspace
