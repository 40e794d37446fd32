#pragma once
/// \file
/// Planning among moving obstacle spaces in space and time. A state is (x [m], y [m], t [s]).
/// Each moving obstacle is a sequence of obstacle spaces at slice times t_0 < ... < t_K; between
/// two slices it is the convex hull of the two polygons lifted to their times, a closed FCL convex
/// shape (the tube); a multi-part space gives one tube per pair of matched parts (matchParts). The
/// ego is a disc of the separation radius; swept along a straight space-time segment it is an
/// oblique prism, also an FCL convex shape, so a whole motion is one collision query. Debian's
/// OMPL 1.5.2 has no SpaceTimeStateSpace, so the space is RealVectorStateSpace(3) with a
/// speed-weighted metric, and the motion validator enforces forward time and the ego's speed bound.
///
/// Inside FCL, time is stored as z = t * time_scale [m] (time_scale: the ego's speed), so shapes
/// have comparable extents on all three axes.

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include <fcl/fcl.h>
#include <ompl/base/Goal.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <obspace/collision/collision.hpp>
#include <obspace/collision/moving_obstacle.hpp>
#include <obspace/obstacle_space/polygon.hpp>

namespace obspace::planning {

/// The closed convex hull of 3-D points as an FCL convex shape (polygonal faces, counter-clockwise
/// seen from outside, validated with throw_if_invalid). Throws InvalidInput when the points do
/// not span a volume (fewer than 4, or all coplanar).
std::shared_ptr<fcl::Convexd> convexHull3d(const std::vector<fcl::Vector3d>& points);

/// The convex hull of polygon a at height za and polygon b at height zb (za < zb).
std::shared_ptr<fcl::Convexd> makeSliceHull(const ConvexPolygon& a, double za,
                                            const ConvexPolygon& b, double zb);

/// The cross-section at fraction f in [0, 1] of the hull of a (f = 0) and b (f = 1): the
/// Minkowski combination (1 - f) a + f b.
ConvexPolygon sliceCrossSection(const ConvexPolygon& a, const ConvexPolygon& b, double f);

/// Moving (and static) obstacle spaces in an FCL broad-phase manager over the time span
/// [0, horizon], with the ego's separation radius.
///
/// const methods are thread-safe.
class SpaceTimeField {
 public:
  /// radius: separation [m] > 0; time_scale: metres per second of the time axis in FCL (> 0);
  /// horizon: last planned time [s] > 0. Every moving obstacle's times must cover [0, horizon].
  SpaceTimeField(const std::vector<MovingObstacle>& obstacles, double radius, double time_scale,
                 double horizon);
  ~SpaceTimeField();
  /// True if the ego disc at p at time t is clear of every obstacle space.
  bool isFree(const Point2& p, double t) const;
  /// True if the ego disc moving straight from (a, ta) to (b, tb), tb > ta, is clear: one query
  /// with the oblique prism it sweeps.
  bool isSegmentFree(const Point2& a, double ta, const Point2& b, double tb) const;
  /// Planar distance [m] at time t from p to the nearest obstacle space's cross-section, minus
  /// the radius (negative: inside).
  double clearance(const Point2& p, double t) const;
  /// The obstacle spaces' cross-sections at time t (one space per obstacle, one part per tube).
  std::vector<ObstacleSpace> crossSections(double t) const;
  double radius() const { return radius_; }
  double timeScale() const { return time_scale_; }
  double horizon() const { return horizon_; }
  /// Number of FCL shapes in the manager (tubes and static prisms).
  std::size_t shapeCount() const { return shapes_.size(); }

 private:
  double radius_, time_scale_, horizon_;
  std::vector<MovingObstacle> obstacles_;
  /// [obstacle][k]: matchParts of slices k and k + 1, computed once; the tubes and the
  /// cross-sections both follow it.
  std::vector<std::vector<std::vector<std::pair<std::size_t, std::size_t>>>> matches_;
  BroadPhase shapes_;
};

/// (x, y, t) as RealVectorStateSpace(3) whose metric weighs time by a share of the ego's speed:
/// d = sqrt(dx^2 + dy^2 + (time_weight * speed * dt)^2).
///
/// Why a share: a motion is feasible when it lies in the forward cone |dxy| <= speed * dt. Nearest
/// neighbours lie in random directions of the metric, and the cone's share of those directions
/// grows as time weighs less: 15% at time_weight 1, 38% at the default 0.25 (half is the limit).
class SpaceTimeStateSpace : public ompl::base::RealVectorStateSpace {
 public:
  /// Bounds: x in [x0, x1], y in [y0, y1], t in [0, horizon]; speed [m/s] > 0.
  SpaceTimeStateSpace(double x0, double x1, double y0, double y1, double horizon, double speed,
                      double time_weight = 0.25);
  double distance(const ompl::base::State* a, const ompl::base::State* b) const override;
  double getMaximumExtent() const override;
  double speed() const { return speed_; }

 private:
  double speed_;
  double weight_;  // metres per second of time difference in the metric
};

/// Seeds for the samplers of one planning run: the n-th sampler allocated after reset(seed) gets
/// a seed derived from (seed, n), so a run's random draws do not depend on what ran before it.
class SeedSequence {
 public:
  void reset(std::uint64_t seed) {
    seed_ = seed;
    count_ = 0;
  }
  std::uint32_t next();

 private:
  std::atomic<std::uint64_t> seed_{1};
  std::atomic<std::uint64_t> count_{0};
};

/// Samples (x, y, t) with t drawn where the state can lie on a speed-bounded path from start (at
/// t = 0) to goal by the horizon, i.e. |p - start| / v <= t <= horizon - |goal - p| / v. Its
/// random generator is seeded from a SeedSequence.
class SpaceTimeSampler : public ompl::base::StateSampler {
 public:
  SpaceTimeSampler(const ompl::base::StateSpace* space, const Point2& start, const Point2& goal,
                   std::uint32_t seed);
  void sampleUniform(ompl::base::State* state) override;
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near,
                         double distance) override;
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean,
                      double stdDev) override;

 private:
  Point2 start_, goal_;
};

/// Reach the goal position (within a tolerance) at any time by the horizon; goal states are
/// sampled at the goal position with t uniform in [earliest arrival, horizon].
class SpaceTimeGoal : public ompl::base::GoalSampleableRegion {
 public:
  SpaceTimeGoal(const ompl::base::SpaceInformationPtr& si, const Point2& start, const Point2& goal,
                double tolerance, std::shared_ptr<SeedSequence> seeds);
  double distanceGoal(const ompl::base::State* state) const override;
  void sampleGoal(ompl::base::State* state) const override;
  unsigned int maxSampleCount() const override;
  /// Restart the goal's random draws from the seed sequence (before each run).
  void reseed();

 private:
  Point2 start_, goal_;
  std::shared_ptr<SeedSequence> seeds_;
  mutable ompl::RNG rng_;
};

/// OMPL state validity over a SpaceTimeField (states of a SpaceTimeStateSpace). An exception
/// from FCL counts as not valid and never escapes. Counts its calls (thread-safe).
class SpaceTimeValidityChecker : public ompl::base::StateValidityChecker,
                                 public FieldQueries<SpaceTimeField> {
 public:
  SpaceTimeValidityChecker(const ompl::base::SpaceInformationPtr& si,
                           std::shared_ptr<const SpaceTimeField> field);
  bool isValid(const ompl::base::State* state) const override;
  double clearance(const ompl::base::State* state) const override;
};

/// OMPL motion validator for space-time segments: time must strictly increase, the planar speed
/// must not exceed the ego's speed bound, the end state must be valid and the swept ego must be
/// clear (one FCL query). Thread-safe; exceptions count as invalid.
class SpaceTimeMotionValidator : public ompl::base::MotionValidator,
                                 public FieldQueries<SpaceTimeField> {
 public:
  SpaceTimeMotionValidator(const ompl::base::SpaceInformationPtr& si,
                           std::shared_ptr<const SpaceTimeField> field, double speed);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  /// Forward in time and within the speed bound.
  bool feasible(const ompl::base::State* s1, const ompl::base::State* s2) const;

  double speed_;
};

}  // namespace obspace::planning
