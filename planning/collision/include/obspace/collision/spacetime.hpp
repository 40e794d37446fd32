#pragma once
/// \file
/// Planning among moving obstacle spaces in space and time. A state has a plane position
/// (x [m], y [m]), a time t [s] and, for a fixed-wing ego, a heading (SpaceTimeView reads them).
/// Each moving obstacle is a sequence of obstacle spaces at slice times t_0 < ... < t_K; between
/// two slices it is the convex hull of the two polygons lifted to their times (the tube); a
/// multi-part space gives one tube per pair of matched parts (matchParts). The ego is a disc of the
/// separation radius; a straight space-time motion is checked exactly against the tubes with
/// dedicated 2-D geometry (tubes.hpp: the disc itself, not a polygon around it). Debian's
/// OMPL 1.5.2 has no SpaceTimeStateSpace, so the space is RealVectorStateSpace(3) with a
/// speed-weighted metric (holonomic ego), or DubinsSpaceTime, a compound of a Dubins space and a
/// time (fixed-wing ego); the motion validator enforces forward time and the ego's speed bounds.
///
/// convexHull3d and makeSliceHull build a tube as an FCL convex shape, for users who check tubes
/// with FCL themselves (and as the reference of the tests); time is then a third axis
/// z = t * time_scale [m].

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <fcl/fcl.h>
#include <ompl/base/Goal.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <obspace/collision/collision.hpp>
#include <obspace/collision/moving_obstacle.hpp>
#include <obspace/collision/tubes.hpp>
#include <obspace/obstacle_space/polygon.hpp>

#include <obspace/collision/planning_namespace.hpp>

namespace obspace::collision {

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

/// Obstacle o's cross-section at time t: a static obstacle's one space; else, between the two
/// slices about t (the first two before the first slice, the last two past the last), each tube
/// of the interval (matchParts) cut at t's fraction of it (sliceCrossSection), the fraction
/// running outside [0, 1] before the first slice and past the last. matches, when given, holds
/// matchParts of every pair of consecutive slices; otherwise the interval's is computed. Throws
/// InvalidInput for a time after the obstacle left (MovingObstacle::presentAt).
ObstacleSpace crossSectionAt(
    const MovingObstacle& o, double t,
    const std::vector<std::vector<std::pair<std::size_t, std::size_t>>>* matches = nullptr);

/// Moving (and static) obstacle spaces as tubes indexed by time (TubeSet) over the time span
/// [0, horizon], with the ego's separation radius.
///
/// const methods are thread-safe.
class SpaceTimeField {
 public:
  /// radius: separation [m] > 0; time_scale: metres per second of a time axis for users who draw
  /// or check tubes in 3-D (> 0; the checks do not use it); horizon: last planned time [s] > 0.
  /// Every moving obstacle's times must cover [0, horizon], or [0, until] for one that leaves
  /// (MovingObstacle::until: absent from every check after it).
  SpaceTimeField(const std::vector<MovingObstacle>& obstacles, double radius, double time_scale,
                 double horizon);
  ~SpaceTimeField();
  /// True if the ego disc at p at time t is clear of every obstacle space.
  bool isFree(const Point2& p, double t) const;
  /// True if the ego disc, grown by margin >= 0 [m], moving straight from (a, ta) to (b, tb),
  /// tb > ta, is clear of every tube at every common time (exact: tubes.hpp).
  bool isSegmentFree(const Point2& a, double ta, const Point2& b, double tb,
                     double margin = 0.0) const;
  /// True if the ego disc is clear along a chain of straight pieces: piece k from (points[k],
  /// times[k]) to (points[k + 1], times[k + 1]), the disc grown by margins[k] >= 0 [m]; times
  /// increase (a curve cut into chords, cutCurve). The same answer as isSegmentFree per piece.
  bool isChainFree(const std::vector<Point2>& points, const std::vector<double>& times,
                   const std::vector<double>& margins) const;
  /// Planar distance [m] at time t from p to the nearest obstacle space's cross-section, minus
  /// the radius (negative: inside).
  double clearance(const Point2& p, double t) const;
  /// The obstacle spaces' cross-sections at time t (one space per obstacle present at t, in
  /// obstacle order, one part per tube).
  std::vector<ObstacleSpace> crossSections(double t) const;
  double radius() const { return radius_; }
  double timeScale() const { return time_scale_; }
  double horizon() const { return horizon_; }
  /// Number of tubes (tubes.hpp): one per matched part pair and slice interval, one per static
  /// part.
  std::size_t shapeCount() const { return tubes_.size(); }
  /// Bytes the field holds: its copies of the obstacles' spaces, the part matches and the tube
  /// index (TubeSet::memoryBytes), allocator overhead aside.
  std::size_t memoryBytes() const;

 private:
  double radius_, time_scale_, horizon_;
  std::vector<MovingObstacle> obstacles_;
  /// [obstacle][k]: matchParts of slices k and k + 1, computed once; the tubes and the
  /// cross-sections both follow it.
  std::vector<std::vector<std::vector<std::pair<std::size_t, std::size_t>>>> matches_;
  TubeSet tubes_;
};

/// The box a space-time space spans and the ego's top speed: x in [x0, x1], y in [y0, y1] [m],
/// t in [0, horizon] [s], speed [m/s].
struct SpaceTimeExtent {
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0, horizon = 0.0, speed = 0.0;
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
  SpaceTimeExtent extent() const;

 private:
  double speed_;
  double weight_;  // metres per second of time difference in the metric
};

/// (x, y, heading, t) for a fixed-wing ego: a compound of a DubinsSpace (dubins.hpp; turning
/// radius [m]; x, y and heading; its distance is the Dubins curve's length) and a
/// RealVectorStateSpace(1) time in [0, horizon], the time weighted by time_weight * speed in the
/// compound's distance, which is directed (not a metric: nearest-neighbour structures must not
/// assume one).
class DubinsSpaceTime : public ompl::base::CompoundStateSpace {
 public:
  DubinsSpaceTime(double x0, double x1, double y0, double y1, double horizon, double turn_radius,
                  double speed, double time_weight = 0.25);
  bool isMetricSpace() const override { return false; }
  bool hasSymmetricDistance() const override { return false; }
  bool hasSymmetricInterpolate() const override { return false; }
  double turnRadius() const { return turn_radius_; }
  const SpaceTimeExtent& extent() const { return extent_; }

 private:
  double turn_radius_;
  SpaceTimeExtent extent_;
};

/// How a space-time state space's states lie in the plane and in time: position, time, the
/// planar length of an interpolated motion (PlaneView) and, for the built-in spaces, writing a
/// state. Built in for SpaceTimeStateSpace (or any RealVectorStateSpace(3): x, y, t) and for
/// compound spaces of a plane space (RealVector >= 2, SE2, Dubins, Reeds-Shepp) and a time (a
/// RealVectorStateSpace(1) or TimeStateSpace), DubinsSpaceTime among them; for any other space
/// give the functions. The time must be interpolated linearly along a motion (as OMPL's
/// compound and real-vector spaces do), so the speed along a motion is constant.
class SpaceTimeView {
 public:
  using TimeOf = std::function<double(const ompl::base::State*)>;
  /// Writes position, heading [rad] (ignored where the space has none) and time into a state.
  using Place = std::function<void(ompl::base::State*, const Point2&, double heading, double time)>;
  /// The built-in view; throws InvalidInput for a space it does not know.
  explicit SpaceTimeView(const ompl::base::StateSpace& space);
  /// A user's view (place may be empty: then the project's samplers and STRRTstar cannot serve
  /// that space).
  SpaceTimeView(PlaneView plane, TimeOf time, Place place = {});
  Point2 xy(const ompl::base::State* s) const { return plane_.xy(s); }
  double time(const ompl::base::State* s) const { return time_(s); }
  const PlaneView& plane() const { return plane_; }
  /// Throws InvalidInput if the view has no Place.
  void place(ompl::base::State* s, const Point2& p, double heading, double t) const;
  /// Sets the time of s, keeping the rest.
  void setTime(ompl::base::State* s, double t) const;

 private:
  PlaneView plane_;
  TimeOf time_;
  Place place_;
  std::function<void(ompl::base::State*, double)> set_time_;
};

/// The ego's speed bounds [m/s] along every motion: min >= 0 (a fixed-wing's stall margin: it
/// cannot hover), max > min.
struct SpeedBounds {
  double min = 0.0;
  double max = 1.0;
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

/// Samples space-time states of a built-in space (SpaceTimeView): x, y uniform in the bounds,
/// heading uniform, and t drawn where the state can lie on a speed-bounded path from start (at
/// t = 0) to goal by the horizon, i.e. |p - start| / v <= t <= horizon - |goal - p| / v. Its
/// random generator is seeded from a SeedSequence.
class SpaceTimeSampler : public ompl::base::StateSampler {
 public:
  SpaceTimeSampler(const ompl::base::StateSpace* space, const SpaceTimeExtent& extent,
                   const Point2& start, const Point2& goal, std::uint32_t seed);
  /// The time window [earliest, latest] of position p with a time bound (-inf, bound] (latest <
  /// earliest: no window).
  std::pair<double, double> window(const Point2& p, double bound) const;
  void sampleUniform(ompl::base::State* state) override;
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near,
                         double distance) override;
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean,
                      double stdDev) override;
  /// A uniform sample with its time in the window under the time bound; false if none was found
  /// in 64 tries.
  bool sampleBounded(ompl::base::State* state, double bound);

 private:
  /// A uniform heading for spaces that have one (compounds), else 0 without a draw.
  double heading();
  SpaceTimeView view_;
  SpaceTimeExtent extent_;
  Point2 start_, goal_;
  bool heading_;
};

/// Reach the goal position (within a tolerance) at any time by the horizon, with any heading;
/// goal states are sampled at the goal position with t uniform in [earliest arrival, horizon]
/// and, for a fixed-wing ego, the heading uniform (a built-in SpaceTimeView's space).
class SpaceTimeGoal : public ompl::base::GoalSampleableRegion {
 public:
  SpaceTimeGoal(const ompl::base::SpaceInformationPtr& si, const SpaceTimeExtent& extent,
                const Point2& start, const Point2& goal, double tolerance,
                std::shared_ptr<SeedSequence> seeds);
  double distanceGoal(const ompl::base::State* state) const override;
  void sampleGoal(ompl::base::State* state) const override;
  unsigned int maxSampleCount() const override;
  /// Restart the goal's random draws from the seed sequence (before each run).
  void reseed();

 private:
  Point2 start_, goal_;
  SpaceTimeView view_;
  SpaceTimeExtent extent_;
  bool heading_;  // the space's states have a heading (compounds): goal headings are drawn
  std::shared_ptr<SeedSequence> seeds_;
  mutable ompl::RNG rng_;
};

/// OMPL state validity over a SpaceTimeField, for any space with a SpaceTimeView (the built-in
/// one by default). An exception counts as not valid and never escapes. Counts its
/// calls (thread-safe).
class SpaceTimeValidityChecker : public ompl::base::StateValidityChecker,
                                 public FieldQueries<SpaceTimeField> {
 public:
  SpaceTimeValidityChecker(const ompl::base::SpaceInformationPtr& si,
                           std::shared_ptr<const SpaceTimeField> field);
  SpaceTimeValidityChecker(const ompl::base::SpaceInformationPtr& si,
                           std::shared_ptr<const SpaceTimeField> field, SpaceTimeView view);
  bool isValid(const ompl::base::State* state) const override;
  double clearance(const ompl::base::State* state) const override;

 private:
  SpaceTimeView view_;
};

/// OMPL motion validator for space-time motions: time must strictly increase, the planar speed
/// along the motion (its planar curve length over its duration) must lie within the speed
/// bounds, the end state must be valid and the swept ego must be clear. A straight motion is one
/// exact query (SpaceTimeField::isSegmentFree); a curved one (Dubins) is cut into pieces (cutCurve)
/// whose space-time chords are checked with the disc grown by the piece's deviation bound (sound:
/// the speed is constant along a motion, so the ego at time t is within that bound of the chord's
/// point at t). Thread-safe; exceptions count as invalid.
class SpaceTimeMotionValidator : public ompl::base::MotionValidator,
                                 public FieldQueries<SpaceTimeField> {
 public:
  /// The built-in view; speeds in [0, speed].
  SpaceTimeMotionValidator(const ompl::base::SpaceInformationPtr& si,
                           std::shared_ptr<const SpaceTimeField> field, double speed);
  /// max_deviation [m] (0: 10% of the field's radius).
  SpaceTimeMotionValidator(const ompl::base::SpaceInformationPtr& si,
                           std::shared_ptr<const SpaceTimeField> field, SpeedBounds speeds,
                           SpaceTimeView view, double max_deviation = 0.0);
  /// True if the motion is forward in time within the speed bounds (no collision check).
  bool feasible(const ompl::base::State* s1, const ompl::base::State* s2) const;
  const SpeedBounds& speeds() const { return speeds_; }
  const SpaceTimeView& view() const { return view_; }
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  /// True if the motion from s1 to s2 up to fraction f is clear.
  bool sweptFree(const ompl::base::State* s1, const ompl::base::State* s2, double f) const;

  SpeedBounds speeds_;
  SpaceTimeView view_;
  double max_deviation_;
};

}  // namespace obspace::collision
