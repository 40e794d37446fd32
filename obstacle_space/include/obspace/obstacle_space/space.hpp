#pragma once
/// \file
/// Obstacle spaces of one or more convex parts: the union is the space.

#include <span>
#include <vector>

#include <obspace/obstacle_space/polygon.hpp>

namespace obspace {

/// A probabilistic obstacle space: the union of one or more convex polygons (parts) [m].
///
/// Every classical generator returns one part; `multi` returns several for multimodal obstacles.
/// Parts may overlap: area() is the exact area of the union, coverage() counts a point once.
/// Invariant (checked on construction): at least one part. Implicitly built from one polygon, so
/// code written for single polygons keeps working.
class ObstacleSpace {
 public:
  /// One part.
  ObstacleSpace(ConvexPolygon polygon);  // NOLINT(google-explicit-constructor): a part is a space
  /// Several parts; throws InvalidInput when there are none.
  explicit ObstacleSpace(std::vector<ConvexPolygon> parts);

  /// The parts, in the generator's order.
  const std::vector<ConvexPolygon>& parts() const { return parts_; }
  /// Number of parts, >= 1.
  std::size_t size() const { return parts_.size(); }
  /// Exact area of the union [m^2] (inclusion-exclusion over the parts' convex intersections,
  /// pruned where an intersection is empty: O(k) for disjoint parts, at most 2^k - 1 clips).
  double area() const;
  /// True if p is inside or on the boundary of some part.
  bool contains(const Point2& p) const;
  /// Euclidean distance [m] from p to the union: 0 inside.
  double distance(const Point2& p) const;
  /// Number of rows of points inside the union (each counted once).
  Eigen::Index countInside(const PointMatrix& points) const;
  /// Share of rows of points inside the union, in [0, 1]; 0 for an empty matrix.
  double coverage(const PointMatrix& points) const;
  /// Every part scaled by s > 0 about its own centroid. The scaled spaces are nested in s (each
  /// part's are), so coverage grows with s: the family certificates calibrate.
  ObstacleSpace scaled(double s) const;
  /// The smallest s >= 0 at which p is inside scaled(s): the smallest part gauge.
  double gauge(const Point2& p) const;
  /// Convex hull of all parts: a single polygon holding the union (what a one-polygon consumer
  /// of a multi-part generator receives).
  ConvexPolygon hull() const;

 private:
  std::vector<ConvexPolygon> parts_;
};

/// Exact area [m^2] of the intersection of two convex polygons (0 when they only touch).
double intersectionArea(const ConvexPolygon& a, const ConvexPolygon& b);

/// coverageScale for a space of parts: the smallest scale within [lo, hi] at which the scaled
/// space's coverage of the points exceeds target; hi if even that is not enough.
double coverageScale(const ObstacleSpace& space, const PointMatrix& points, double target,
                     double lo = 0.3, double hi = 4.0);

}  // namespace obspace
