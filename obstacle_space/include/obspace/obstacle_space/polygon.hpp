#pragma once
/// \file
/// Convex polygons: the representation of every probabilistic obstacle space.

#include <span>
#include <vector>

#include <obspace/obstacle_space/samples.hpp>

namespace obspace {

/// A convex polygon in the world frame [m].
///
/// Invariants, checked on construction (InvalidInput otherwise):
/// - at least 3 vertices, all finite;
/// - counter-clockwise order, every turn strictly left (no repeated or collinear vertices, so the
///   polygon is strictly convex and has positive area).
/// Containment is closed: a point on an edge is inside (with a relative slack of 1e-12).
class ConvexPolygon {
 public:
  /// Validates and takes counter-clockwise vertices; a clockwise or non-convex list is refused.
  explicit ConvexPolygon(std::vector<Point2> ccw_vertices);

  /// The parallelogram corner, corner + e1, corner + e1 + e2, corner + e2, ordered
  /// counter-clockwise whatever the sign of e1 x e2; throws if e1 and e2 are parallel.
  static ConvexPolygon parallelogram(const Point2& corner, const Point2& e1, const Point2& e2);

  /// Convex hull of the points (Andrew's monotone chain); throws if they span no area.
  static ConvexPolygon convexHull(std::span<const Point2> points);

  /// Vertices, counter-clockwise [m].
  const std::vector<Point2>& vertices() const { return vertices_; }
  /// Number of vertices.
  std::size_t size() const { return vertices_.size(); }
  /// Area [m^2], > 0.
  double area() const;
  /// Area centroid [m].
  Point2 centroid() const;
  /// True if p is inside or on the boundary.
  bool contains(const Point2& p) const;
  /// Euclidean distance [m] from p to the polygon: 0 inside or on the boundary.
  double distance(const Point2& p) const;
  /// Number of rows of points inside or on the boundary.
  Eigen::Index countInside(const PointMatrix& points) const;
  /// Sets inside[i] for every row i of points inside or on the boundary (the same test as
  /// countInside); flags already set stay set, so calls over several polygons mark their union.
  void markInside(const PointMatrix& points, std::span<unsigned char> inside) const;
  /// Share of rows of points inside, in [0, 1]; 0 for an empty matrix. Affine-invariant:
  /// coverage(P, X) == coverage(A P + b, A X + b) for any invertible A.
  double coverage(const PointMatrix& points) const;
  /// The polygon mapped by p -> A p + b (A invertible); the order is reversed when det A < 0
  /// so the result stays counter-clockwise.
  ConvexPolygon transformed(const Eigen::Matrix2d& A, const Point2& b) const;
  /// The polygon scaled by s > 0 about its centroid (the calibration of nn and evaluate).
  ConvexPolygon scaled(double s) const;

 private:
  std::vector<Point2> vertices_;
  // Half-planes n_k . p <= c_k, one per edge, for the batched test.
  std::vector<double> nx_, ny_, c_;
};

/// The smallest scale about the centroid, within [lo, hi], at which the polygon's coverage of the
/// points exceeds target (bisection to 1e-9 relative); hi if even that is not enough. Coverage
/// grows with the scale because the scaled polygons are nested. Defined with the multi-part
/// overload (space.hpp), which gives the same result for a one-part space.
double coverageScale(const ConvexPolygon& polygon, const PointMatrix& points, double target,
                     double lo = 0.3, double hi = 4.0);

/// The Minkowski mean (P_1 + ... + P_m) / m of m >= 1 convex polygons: the convex polygon whose
/// support function in every direction is the mean of theirs (an ensemble's space, nn's
/// option ensemble). The mean of one polygon is that polygon.
ConvexPolygon minkowskiMean(std::span<const ConvexPolygon> polygons);

/// The gauge of p for the polygon about its centroid c: the smallest s >= 0 with p inside
/// c + s (polygon - c). Scaled copies about the centroid are nested, so p is inside the polygon
/// scaled by s exactly when s >= gauge.
double gauge(const ConvexPolygon& polygon, const Point2& p);

}  // namespace obspace
