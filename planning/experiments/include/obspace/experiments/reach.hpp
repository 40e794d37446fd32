#pragma once
/// \file
/// Culling by the ego's reachable region (scene key `spaces: {cull: reachable}`; docs/scale.md,
/// "Culling by the reachable region"): a space-time scene's obstacle slices that no plan can come
/// near are not generated.
///
/// Every state of a plan leaves the start at time 0, moves at most at the ego's top speed v and
/// ends within the goal tolerance by the horizon T, so at time t it lies within v t of the start
/// and within v (T - t) + tolerance of the goal. A slice's space is assumed to lie within its
/// bound: the bounding box of its visible samples grown on every side by its larger side times
/// the certificate's scale (never below 1). A slice is generated unless both tubes it belongs to
/// (to the slices before and after it) keep their bounds out of that region, grown by a margin;
/// a slice left out gets a placeholder, a tiny triangle at its bound's centre, so every tube the
/// planner can meet is the one it would meet without culling. The assumption is checked on every
/// space that is generated (buildSpaces refuses a space outside its bound).

#include <vector>

#include <obspace/experiments/scene.hpp>
#include <obspace/obstacle_space/polygon.hpp>
#include <obspace/obstacle_space/samples.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// An axis-aligned box [m].
struct Box {
  Point2 lo{0.0, 0.0}, hi{0.0, 0.0};
  bool contains(const Box& b) const {
    return lo.x() <= b.lo.x() && lo.y() <= b.lo.y() && hi.x() >= b.hi.x() && hi.y() >= b.hi.y();
  }
  Box merged(const Box& b) const { return {lo.cwiseMin(b.lo), hi.cwiseMax(b.hi)}; }
  Point2 centre() const { return 0.5 * (lo + hi); }
  /// Euclidean distance from p to the box [m] (0 inside).
  double distance(const Point2& p) const;
};

/// The bounding box of a polygon's vertices.
Box boundingBox(const ConvexPolygon& polygon);

/// Where a slice's space is assumed to lie (see the file comment): the visible samples' bounding
/// box grown on every side by its larger side times max(scale, 1).
Box spaceBound(const PointMatrix& visible, double scale);

/// The region a plan of a space-time scene can occupy, grown by a margin [m] that covers the
/// planning radius, the fixed-wing plan's turning and the flyable blend (docs/scale.md).
class ReachableRegion {
 public:
  /// Throws InvalidInput for a scene with no moving obstacle or a closed-loop replan's problem
  /// (Scene::start_time > 0).
  explicit ReachableRegion(const Scene& scene);

  /// False only if no state of a plan at a time in [t0, t1] comes within the margin of the box.
  bool meets(const Box& box, double t0, double t1) const;

 private:
  Point2 start_, goal_;
  double speed_, horizon_, tolerance_, margin_;
};

/// Per slice of one obstacle (bounds and times in slice order; one slice: a static obstacle that
/// holds all horizon), whether its space can matter to a plan: one of its tubes' merged bounds
/// meets the region over the tube's times.
std::vector<bool> slicesToGenerate(const std::vector<Box>& bounds, const std::vector<double>& times,
                                   const ReachableRegion& region);

/// The space standing in for a slice that is not generated: a triangle of 1 mm at the bound's
/// centre (inside the bound, so the tubes it joins stay where no plan can meet them).
ObstacleSpace placeholderSpace(const Box& bound);

}  // namespace obspace::experiments
