#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/polygon.hpp>

#include "planar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace obspace {

using detail::cross;

ConvexPolygon::ConvexPolygon(std::vector<Point2> ccw_vertices)
    : vertices_(std::move(ccw_vertices)) {
  const std::size_t n = vertices_.size();
  if (n < 3) {
    throw InvalidInput("a polygon needs at least 3 vertices, got " + std::to_string(n));
  }
  double extent = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!vertices_[k].allFinite()) {
      throw InvalidInput("polygon vertex " + std::to_string(k) + " is not finite");
    }
    extent = std::max(extent, (vertices_[k] - vertices_[0]).cwiseAbs().maxCoeff());
  }
  if (!(extent > 0.0)) {
    throw InvalidInput("polygon vertices are all identical");
  }
  // Strict left turns at every vertex, and the turns add up to one revolution (a star-shaped
  // self-intersecting list also turns left everywhere but winds more than once).
  const double eps = 1e-12 * extent * extent;
  double winding = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Point2 e0 = vertices_[(k + 1) % n] - vertices_[k];
    const Point2 e1 = vertices_[(k + 2) % n] - vertices_[(k + 1) % n];
    const double turn = cross(e0, e1);
    if (!(turn > eps)) {
      throw InvalidInput("polygon is not strictly convex and counter-clockwise at vertex " +
                         std::to_string((k + 1) % n));
    }
    winding += std::atan2(turn, e0.dot(e1));
  }
  if (std::abs(winding - 2.0 * std::numbers::pi) > 1e-6) {
    throw InvalidInput("polygon vertices wind more than once (self-intersecting)");
  }
  nx_.resize(n);
  ny_.resize(n);
  c_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Point2& a = vertices_[k];
    const Point2& b = vertices_[(k + 1) % n];
    // Outward normal of a counter-clockwise edge a->b is (dy, -dx).
    nx_[k] = b.y() - a.y();
    ny_[k] = a.x() - b.x();
    c_[k] = nx_[k] * a.x() + ny_[k] * a.y();
  }
  // Closed containment with a relative slack of 1e-12, so vertices and edge points test inside
  // despite rounding in n . p.
  double reach = 0.0;
  for (const Point2& v : vertices_)
    reach = std::max(reach, v.cwiseAbs().maxCoeff());
  for (std::size_t k = 0; k < n; ++k) {
    c_[k] += 1e-12 * (std::abs(nx_[k]) + std::abs(ny_[k])) * reach;
  }
}

ConvexPolygon ConvexPolygon::parallelogram(const Point2& corner, const Point2& e1,
                                           const Point2& e2) {
  if (cross(e1, e2) > 0.0) {
    return ConvexPolygon({corner, corner + e1, corner + e1 + e2, corner + e2});
  }
  return ConvexPolygon({corner, corner + e2, corner + e1 + e2, corner + e1});
}

ConvexPolygon ConvexPolygon::convexHull(std::span<const Point2> points) {
  std::vector<Point2> p(points.begin(), points.end());
  std::sort(p.begin(), p.end(), [](const Point2& a, const Point2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) {
    throw InvalidInput("convex hull needs at least 3 distinct points");
  }
  // Turns up to the constructor's tolerance count as straight (its extent is the same: the
  // farthest coordinate from p[0] is at a hull vertex), so the hull always passes its check.
  double extent = 0.0;
  for (const Point2& q : p)
    extent = std::max(extent, (q - p[0]).cwiseAbs().maxCoeff());
  const double eps = 1e-12 * extent * extent;
  std::vector<Point2> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 1] - hull[k - 2], p[i] - hull[k - 2]) <= eps)
      --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {  // upper chain
    while (k >= t && cross(hull[k - 1] - hull[k - 2], p[i - 1] - hull[k - 2]) <= eps)
      --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  if (hull.size() < 3) {
    throw InvalidInput("convex hull of collinear points has no area");
  }
  return ConvexPolygon(std::move(hull));
}

double ConvexPolygon::area() const {
  return detail::shoelace(vertices_);
}

Point2 ConvexPolygon::centroid() const {
  // Relative to the first vertex: with absolute coordinates far from the origin (1e6 m) the
  // cross products cancel and the centroid is off by tenths of a metre.
  const Point2 o = vertices_.front();
  Point2 sum = Point2::Zero();
  double twice = 0.0;
  for (std::size_t k = 0; k < vertices_.size(); ++k) {
    const Point2 a = vertices_[k] - o;
    const Point2 b = vertices_[(k + 1) % vertices_.size()] - o;
    const double w = cross(a, b);
    sum += w * (a + b);
    twice += w;
  }
  return o + sum / (3.0 * twice);
}

bool ConvexPolygon::contains(const Point2& p) const {
  for (std::size_t k = 0; k < nx_.size(); ++k) {
    if (nx_[k] * p.x() + ny_[k] * p.y() > c_[k])
      return false;
  }
  return true;
}

double ConvexPolygon::distance(const Point2& p) const {
  if (contains(p))
    return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < vertices_.size(); ++k) {
    const Point2& a = vertices_[k];
    const Point2& b = vertices_[(k + 1) % vertices_.size()];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

Eigen::Index ConvexPolygon::countInside(const PointMatrix& points) const {
  const Eigen::Index n = points.rows();
  const double* x = points.col(0).data();
  const double* y = points.col(1).data();
  const std::size_t m = nx_.size();
  Eigen::Index count = 0;
  // Edges outer, points inner, over blocks: the inner loop is branch-free and vectorises.
  constexpr Eigen::Index kBlock = 512;
  unsigned char inside[kBlock];
  for (Eigen::Index start = 0; start < n; start += kBlock) {
    const Eigen::Index len = std::min(kBlock, n - start);
    std::fill(inside, inside + len, static_cast<unsigned char>(1));
    for (std::size_t k = 0; k < m; ++k) {
      const double a = nx_[k], b = ny_[k], c = c_[k];
      for (Eigen::Index i = 0; i < len; ++i) {
        inside[i] &= static_cast<unsigned char>(a * x[start + i] + b * y[start + i] <= c);
      }
    }
    for (Eigen::Index i = 0; i < len; ++i)
      count += inside[i];
  }
  return count;
}

void ConvexPolygon::markInside(const PointMatrix& points, std::span<unsigned char> inside) const {
  if (static_cast<Eigen::Index>(inside.size()) != points.rows())
    throw InvalidInput("markInside: one flag per point is needed");
  const double* x = points.col(0).data();
  const double* y = points.col(1).data();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    if (inside[static_cast<std::size_t>(i)])
      continue;
    bool in = true;
    for (std::size_t k = 0; k < nx_.size() && in; ++k)
      in = nx_[k] * x[i] + ny_[k] * y[i] <= c_[k];
    inside[static_cast<std::size_t>(i)] = static_cast<unsigned char>(in);
  }
}

double ConvexPolygon::coverage(const PointMatrix& points) const {
  if (points.rows() == 0)
    return 0.0;
  return static_cast<double>(countInside(points)) / static_cast<double>(points.rows());
}

ConvexPolygon ConvexPolygon::transformed(const Eigen::Matrix2d& A, const Point2& b) const {
  if (!(std::abs(A.determinant()) > 0.0)) {
    throw InvalidInput("transform matrix is singular");
  }
  std::vector<Point2> out;
  out.reserve(vertices_.size());
  for (const Point2& v : vertices_)
    out.push_back(A * v + b);
  if (A.determinant() < 0.0)
    std::reverse(out.begin(), out.end());
  return ConvexPolygon(std::move(out));
}

ConvexPolygon ConvexPolygon::scaled(double s) const {
  if (!(s > 0.0) || !std::isfinite(s))
    throw InvalidInput("polygon scale must be positive");
  const Point2 c = centroid();
  return transformed(s * Eigen::Matrix2d::Identity(), (1.0 - s) * c);
}

ConvexPolygon minkowskiMean(std::span<const ConvexPolygon> polygons) {
  if (polygons.empty())
    throw InvalidInput("the Minkowski mean needs at least one polygon");
  if (polygons.size() == 1)
    return polygons.front();
  // The sum's vertices are among the pairwise sums of the addends' vertices: the hull of those.
  std::vector<Point2> sum = polygons.front().vertices();
  for (std::size_t k = 1; k < polygons.size(); ++k) {
    std::vector<Point2> pairs;
    pairs.reserve(sum.size() * polygons[k].size());
    for (const Point2& a : sum) {
      for (const Point2& b : polygons[k].vertices())
        pairs.push_back(a + b);
    }
    sum = ConvexPolygon::convexHull(pairs).vertices();
  }
  const double m = static_cast<double>(polygons.size());
  for (Point2& v : sum)
    v /= m;
  return ConvexPolygon::convexHull(sum);
}

double gauge(const ConvexPolygon& polygon, const Point2& p) {
  const Point2 c = polygon.centroid();
  const std::vector<Point2>& v = polygon.vertices();
  double g = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Point2 a = v[k], b = v[(k + 1) % v.size()];
    const Point2 normal(b.y() - a.y(), a.x() - b.x());  // outward for counter-clockwise vertices
    g = std::max(g, normal.dot(p - c) / normal.dot(a - c));
  }
  return g;
}

}  // namespace obspace
