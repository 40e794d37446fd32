#pragma once
/// \file
/// Exact space-time checks of the ego disc against obstacle tubes, with dedicated 2-D geometry
/// (no FCL, no hull built per query).
///
/// A tube is one obstacle part between two slice times: the convex hull of polygon a lifted to
/// time t0 and polygon b lifted to t1. Its cross-section at time t is the Minkowski blend
/// (1 - f) a + f b, f = (t - t0) / (t1 - t0). A static part is a tube with a == b over all time.
///
/// The check. The ego's centre moves straight in space-time, c(t) = pa + (t - ta) / (tb - ta)
/// (pb - pa). Over a window [s0, s1] of common time, c is affine in f as well, so the
/// cross-sections seen from the ego, (1 - f) a + f b - c(t), are the cross-sections of another
/// tube; their union over the window is that tube's projection on the plane: the convex polygon P =
/// conv(C(s0) u C(s1)), C(s) = (1 - f(s)) a + f(s) b - c(s). The disc of radius r touches the tube
/// during the window exactly when P comes within r of the origin. That is decided by a 2-D GJK on
/// P's support function h_P(d) = max over the two ends of (1 - f) h_a(d) + f h_b(d) - d.c, one pass
/// over a's and b's vertices per step: a point of P within r proves contact, a direction d with min
/// over P of d.p > r |d| proves clearance, and an undecided run (at most 64 steps, or converged
/// within 1e-12 relative of the radius) counts as contact. So the check never accepts a motion
/// whose disc touches a tube, and rejects only motions that pass within a rounding error of the
/// radius.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <obspace/collision/detail/box_grid.hpp>
#include <obspace/obstacle_space/polygon.hpp>

#include <obspace/collision/planning_namespace.hpp>

namespace obspace::collision {

/// One tube (see the file comment): polygon a at time t0, polygon b at time t1 > t0. A static
/// part: a == b, t0 = -infinity, t1 = +infinity (TubeSpec::fixed).
struct TubeSpec {
  ConvexPolygon a, b;
  double t0 = 0.0, t1 = 0.0;
  static TubeSpec fixed(const ConvexPolygon& part);
};

/// True if the disc of radius r >= 0 about the point moving straight from (pa, ta) to (pb, tb),
/// tb >= ta (equal: one instant), touches the tube at a common time (touching counts).
bool segmentTouchesTube(const TubeSpec& tube, const Point2& pa, double ta, const Point2& pb,
                        double tb, double r);

/// Tubes indexed for space-time queries: each moving tube's planar box and time span, in uniform
/// time buckets over [0, horizon] (times outside fall in the end buckets), and within
/// each bucket a uniform planar grid over the boxes (detail/box_grid.hpp); static tubes in a grid
/// of their own. A query visits the buckets its time span covers and the cells its planar box
/// covers, tests each tube once (in the bucket where the common time starts, the cell where the
/// boxes' overlap starts) by box and time, then exactly (segmentTouchesTube's geometry). The tubes
/// tested are exactly those whose box and time span meet the query's, so the answers are those of
/// a scan over every tube. Built once; const methods are thread-safe (no mutable state).
class TubeSet {
 public:
  /// horizon [s] > 0; buckets >= 1. Throws InvalidInput for a tube with t1 <= t0 or empty
  /// polygons, or non-finite vertices.
  TubeSet(const std::vector<TubeSpec>& tubes, double horizon, std::size_t buckets);
  /// True if the disc of radius r about the point moving from (pa, ta) to (pb, tb), tb >= ta,
  /// touches any tube.
  bool hits(const Point2& pa, double ta, const Point2& pb, double tb, double r) const;
  /// True if the disc touches any tube along a chain of straight space-time pieces: piece k runs
  /// from (points[k], times[k]) to (points[k + 1], times[k + 1]) with the disc's radius
  /// r + margins[k]; times increase. The tubes near the whole chain are found once.
  bool hitsChain(const std::vector<Point2>& points, const std::vector<double>& times,
                 const std::vector<double>& margins, double r) const;
  std::size_t size() const { return tubes_.size(); }
  /// Bytes the set holds: vertices, tubes, boxes and grids (allocator overhead aside).
  std::size_t memoryBytes() const;

 private:
  struct Tube {
    std::uint32_t a, na, b, nb;  // vertex ranges in vertices_
    std::uint32_t bucket0;       // the bucket of t0 (moving tubes)
    double t0, t1;
    detail::Box box;  // the planar box of a and b
  };
  bool touches(std::uint32_t id, const Point2& pa, double ta, const Point2& pb, double tb,
               double r) const;
  /// Calls visit(id) for each tube whose box meets [lo, hi] and whose time span meets [ta, tb],
  /// each once, until it returns true (then true).
  template <class Visit>
  bool anyNear(const Point2& lo, const Point2& hi, double ta, double tb, Visit&& visit) const;
  /// The bucket whose half-open time span [k w, (k + 1) w) holds t, clamped to the buckets.
  std::size_t bucketOf(double t) const;
  /// The bucket whose span (k w, (k + 1) w] holds t, clamped. A tube is in buckets bucketOf(t0)
  /// to bucketBelow(t1) (a slice time on a boundary adds no bucket) and a query visits
  /// bucketBelow(ta) to bucketOf(tb): every common time lies in a bucket both visit.
  std::size_t bucketBelow(double t) const;
  /// Bucket index k clamped to the buckets (NaN: 0).
  std::size_t clampBucket(double k) const;

  std::vector<Point2> vertices_;
  std::vector<Tube> tubes_;
  detail::BoxGrid fixed_;                 // static tubes
  std::vector<detail::BoxGrid> buckets_;  // moving tubes by time bucket
  double width_;                          // of a bucket [s]
};

}  // namespace obspace::collision
