#include <obspace/experiments/reach.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace obspace::experiments {

double Box::distance(const Point2& p) const {
  const Point2 d = (lo - p).cwiseMax(p - hi).cwiseMax(Point2::Zero());
  return d.norm();
}

Box boundingBox(const ConvexPolygon& polygon) {
  Box b{polygon.vertices().front(), polygon.vertices().front()};
  for (const Point2& v : polygon.vertices())
    b = b.merged({v, v});
  return b;
}

Box spaceBound(const PointMatrix& visible, double scale) {
  if (visible.rows() == 0)
    throw InvalidInput("reachable culling: a slice has no visible samples");
  const Point2 lo = visible.colwise().minCoeff().transpose();
  const Point2 hi = visible.colwise().maxCoeff().transpose();
  const double grow = (hi - lo).maxCoeff() * std::max(scale, 1.0);
  return {lo - Point2::Constant(grow), hi + Point2::Constant(grow)};
}

ReachableRegion::ReachableRegion(const Scene& scene)
    : start_(scene.start),
      goal_(scene.goal),
      speed_(scene.speed),
      horizon_(scene.horizon),
      tolerance_(scene.goal_tolerance) {
  if (!scene.moving())
    throw InvalidInput("reachable culling applies to a space-time scene (a moving obstacle)");
  if (scene.start_time > 0.0)
    throw InvalidInput("reachable culling: a closed-loop replan's problem is not culled");
  // Twice the planning radius (the separation grown by the tracking limit), and a fixed-wing
  // plan's turning radius on top: the flyable blend rounds corners within it.
  const double radius = scene.separation * (1.0 + kTrackingLimit);
  margin_ = 2.0 * radius + (scene.fixedWing() ? scene.planTurnRadius() : 0.0);
}

bool ReachableRegion::meets(const Box& box, double t0, double t1) const {
  const double from_start = box.distance(start_) - margin_;
  const double from_goal = box.distance(goal_) - margin_ - tolerance_;
  // A state at time t in [t0, t1] within the margin of the box is within v t1 of the start,
  // within v (T - t0) + tolerance of the goal, and both distances sum to at most v T + tolerance.
  return from_start <= speed_ * t1 && from_goal <= speed_ * (horizon_ - t0) &&
         from_start + from_goal <= speed_ * horizon_;
}

std::vector<bool> slicesToGenerate(const std::vector<Box>& bounds, const std::vector<double>& times,
                                   const ReachableRegion& region) {
  if (bounds.size() != times.size() || bounds.empty())
    throw InvalidInput("reachable culling: one bound per slice time needed");
  std::vector<bool> keep(bounds.size(), false);
  if (bounds.size() == 1) {  // a static obstacle holds over the whole horizon
    keep[0] = region.meets(bounds[0], 0.0, std::numeric_limits<double>::infinity());
    return keep;
  }
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    if (region.meets(bounds[k].merged(bounds[k + 1]), times[k], times[k + 1]))
      keep[k] = keep[k + 1] = true;
  }
  return keep;
}

ObstacleSpace placeholderSpace(const Box& bound) {
  const Point2 c = bound.centre();
  constexpr double kSide = 1e-3;  // m
  return ObstacleSpace(ConvexPolygon({c, c + Point2(kSide, 0.0), c + Point2(0.0, kSide)}));
}

}  // namespace obspace::experiments
