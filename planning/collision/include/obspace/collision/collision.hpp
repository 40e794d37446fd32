#pragma once
/// \file
/// Obstacle spaces as a collision layer for OMPL, for any state space whose states lie in the
/// plane: the ego is a disc whose radius is the required separation. Planar checks are exact 2-D
/// geometry; makePrism gives a polygon as an FCL convex prism (what the space-time layer and
/// users who keep their own FCL scene need). World frame, (x, y) [m].

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include <fcl/fcl.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSpace.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/util/Console.h>

#include <obspace/collision/detail/box_grid.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/space.hpp>

#include <obspace/collision/planning_namespace.hpp>

namespace obspace::collision {

class DubinsSpace;

/// The polygon as a closed FCL convex prism from z0 to z1: top face counter-clockwise seen from
/// above, bottom face reversed, one quad per side; validated with throw_if_invalid.
std::shared_ptr<fcl::Convexd> makePrism(const ConvexPolygon& polygon, double z0 = -1.0,
                                        double z1 = 1.0);

/// FCL shapes (at the identity pose) in a DynamicAABBTree broad-phase manager: the collision
/// set that ObstacleField and SpaceTimeField query. const methods are thread-safe.
class BroadPhase {
 public:
  explicit BroadPhase(const std::vector<std::shared_ptr<fcl::CollisionGeometryd>>& shapes);
  ~BroadPhase();
  /// True if the query object touches any shape (broad phase, then narrow phase).
  bool hits(fcl::CollisionObjectd& query) const;
  std::size_t size() const { return objects_.size(); }
  const fcl::CollisionObjectd& object(std::size_t k) const { return *objects_[k]; }

 private:
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager_;
};

/// Static obstacle spaces with the ego's separation radius, checked exactly in the plane.
///
/// The planar world is 2-D, so the narrow phase is exact 2-D geometry: the ego disc at p touches
/// a part when the part's distance to p is at most the radius, and the disc swept along a
/// segment touches it when the segment's distance to the part is at most the radius (a true
/// disc, not a polygon; the distance is 0 where they cross). Each part keeps its axis-aligned box
/// for a quick reject. This is exact, and a segment among 20 obstacles takes 146 ns against 9.5 us
/// with an FCL hull per call (docs/performance.md); the space-time layer (tubes.hpp) has exact
/// geometry of its own.
///
/// Broad phase (detail/box_grid.hpp): the parts' boxes are binned once into a uniform grid (about
/// one part per cell, cells no smaller than the median part), so a query visits only the cells its
/// inflated box covers and tests each part there once (in the cell holding the lower-left corner of
/// the two boxes' overlap). A query whose box covers more cells than there are parts scans every
/// box instead. Either way the parts tested are exactly those whose boxes meet the query's, so the
/// answers are those of a scan over all parts.
///
/// const methods are thread-safe (no mutable state).
class ObstacleField {
 public:
  /// radius: required separation [m], > 0.
  ObstacleField(const std::vector<ConvexPolygon>& obstacles, double radius);
  /// Obstacle spaces of one or more parts: every part is checked as its own convex polygon.
  ObstacleField(const std::vector<ObstacleSpace>& obstacles, double radius);
  ~ObstacleField();
  /// True if a disc of the separation radius at p is clear of every obstacle.
  bool isFree(const Point2& p) const;
  /// True if the disc of radius (separation + margin) swept straight from a to b is clear of
  /// every obstacle; margin >= 0 [m] (what a curved motion adds for its deviation from the chord).
  bool isSegmentFree(const Point2& a, const Point2& b, double margin = 0.0) const;
  /// Distance [m] from p to the nearest obstacle, minus the radius (negative: inside).
  double clearance(const Point2& p) const;
  double radius() const { return radius_; }
  std::size_t partCount() const { return polygons_.size(); }
  /// Bytes the field holds: its copies of the polygons (vertices and edge half-planes), their
  /// boxes and the grid (allocator overhead aside).
  std::size_t memoryBytes() const;

 private:
  bool partTouches(std::size_t k, const Point2& a, const Point2& b, double r) const;
  double radius_;
  std::vector<ConvexPolygon> polygons_;
  detail::BoxGrid grid_;  // over the polygons' boxes
};

/// The first exception an OMPL callback of a checker or validator met that is not an answer
/// (anything but InvalidInput: std::bad_alloc, a logic error, a bug). OMPL's callbacks return
/// bool and its planners are not written for exceptions, so the callback records it and answers
/// "not valid"; faultCondition() ends the planner's solve() and takeQueryFault() /
/// rethrowQueryFault() hand the exception to the caller after it. Thread-safe.
class QueryFault {
 public:
  /// Keeps e if it is the first since the last take().
  void record(std::exception_ptr e) noexcept;
  bool raised() const noexcept { return raised_.load(std::memory_order_acquire); }
  /// The recorded exception (null if none), cleared.
  std::exception_ptr take() noexcept;

 private:
  std::atomic<bool> raised_{false};
  std::mutex mutex_;
  std::exception_ptr first_;
};

/// What every obspace checker and validator has, whatever its field: its QueryFault.
class FaultReporting {
 public:
  QueryFault& fault() const { return *fault_; }
  /// The same, shared (what faultCondition() keeps).
  const std::shared_ptr<QueryFault>& sharedFault() const { return fault_; }

 protected:
  /// Runs a callback's query: its answer; `unanswered` when it throws. An InvalidInput is the
  /// field's own refusal of a state or motion it cannot answer for (a non-finite position, a
  /// motion of non-finite length): not valid, as the planner should take it. Any other exception
  /// is recorded as the fault.
  template <typename R, typename F>
  R guarded(R unanswered, F&& query) const noexcept {
    try {
      return query();
    } catch (const InvalidInput&) {
      return unanswered;
    } catch (...) {  // recorded here, rethrown by the planner's caller (rethrowQueryFault)
      fault_->record(std::current_exception());
      return unanswered;
    }
  }

 private:
  std::shared_ptr<QueryFault> fault_ = std::make_shared<QueryFault>();
};

/// True once the validity checker or the motion validator of si (obspace's; others never) has
/// recorded a fault: or it into a planner's termination condition so that solve() ends then.
ompl::base::PlannerTerminationCondition faultCondition(const ompl::base::SpaceInformationPtr& si);
/// The first fault the validity checker or the motion validator of si recorded (null if none);
/// both are cleared.
std::exception_ptr takeQueryFault(const ompl::base::SpaceInformation& si);
/// Rethrows takeQueryFault(si) when there is one: call it after solve() and after anything else
/// that checks states or motions (path simplification).
void rethrowQueryFault(const ompl::base::SpaceInformation& si);

/// Opt-in process setting for applications (the library never calls it): OMPL's messages at
/// min_level and above go to stderr as "ompl: <text>", the rest nowhere (OMPL's own handler prints
/// its INFO lines on stdout, where results go). Sets OMPL's process-wide handler and log level.
void sendOmplMessagesToStderr(ompl::msg::LogLevel min_level = ompl::msg::LOG_WARN);

/// What the OMPL checkers and validators of a field share: the field they query, swappable
/// between planning runs (never during one), a thread-safe count of their calls, and their fault.
template <typename Field>
class FieldQueries : public FaultReporting {
 public:
  /// Swap the field (between planning runs, never during one).
  void setField(std::shared_ptr<const Field> field) { field_ = std::move(field); }
  const Field& field() const { return *field_; }
  /// isValid() or checkMotion() calls since construction or resetCalls() (thread-safe).
  std::uint64_t calls() const { return calls_.load(); }
  void resetCalls() { calls_ = 0; }

 protected:
  explicit FieldQueries(std::shared_ptr<const Field> field) : field_(std::move(field)) {}
  void countCall() const { ++calls_; }
  /// Counts a motion in OMPL's MotionValidator::valid_ / invalid_ (plain unsigned members, read
  /// by OMPL after planning) atomically: parallel planners check motions from several threads.
  static void countMotion(bool ok, unsigned int& valid, unsigned int& invalid) {
    std::atomic_ref<unsigned int>(ok ? valid : invalid).fetch_add(1, std::memory_order_relaxed);
  }
  std::shared_ptr<const Field> field_;

 private:
  mutable std::atomic<std::uint64_t> calls_{0};
};

/// Maps an OMPL state to its position in the plane (x, y) [m].
using PlaneProjection = std::function<Point2(const ompl::base::State*)>;
/// The planar length [m] of the curve a state space's interpolate() follows from a to b.
using PlanarLength = std::function<double(const ompl::base::State*, const ompl::base::State*)>;

/// The built-in projection for a state space: RealVectorStateSpace of dimension >= 2 (its first
/// two coordinates), SE2StateSpace and its subclasses (Dubins, Reeds-Shepp: x, y), or a compound
/// space whose first component is one of those. Throws InvalidInput naming the space otherwise
/// (pass your own projection then), so a state is never cast to the wrong type.
PlaneProjection planeProjection(const ompl::base::StateSpace& space);

/// True if the space's own interpolation between two states moves straight in the plane
/// (RealVector, SE2, or a compound whose first component is one), so a chord check is exact.
/// Dubins and Reeds-Shepp curves are not.
bool interpolatesStraightInPlane(const ompl::base::StateSpace& space);

/// How a state space's states and motions lie in the plane: the position of a state and the
/// planar length of the curve interpolate() follows between two states. Built in for the spaces
/// planeProjection() knows (a straight space's length is the chord; Dubins and Reeds-Shepp: the
/// space's distance, which is the curve's length); for any other space pass a projection and,
/// if its interpolation is not straight in the plane, the curve length.
class PlaneView {
 public:
  /// The built-in view; throws InvalidInput for a space planeProjection() does not know.
  explicit PlaneView(const ompl::base::StateSpace& space);
  /// A user's view: length empty means the space interpolates straight in the plane.
  explicit PlaneView(PlaneProjection xy, PlanarLength length = {});
  Point2 xy(const ompl::base::State* s) const { return xy_(s); }
  /// Planar length [m] of the interpolated curve from a to b (>= the chord).
  double length(const ompl::base::State* a, const ompl::base::State* b) const;
  /// True if motions are straight segments in the plane (one chord checks them exactly).
  bool straight() const { return !length_; }
  /// True if the disc of radius margin about p lies within the plane bounds of the built-in
  /// space (always true for a user's view, which has none).
  bool inside(const Point2& p, double margin) const;
  /// The plane component when it is a DubinsSpace (dubins.hpp), else null: cutCurve then cuts
  /// the path's arcs directly instead of halving the interpolation.
  const DubinsSpace* dubins() const { return dubins_; }
  /// The plane component's state of s (the built-in view of a Dubins space).
  const ompl::base::State* planeStateOf(const ompl::base::State* s) const;

 private:
  PlaneProjection xy_;
  const DubinsSpace* dubins_ = nullptr;
  int depth_ = 0;
  PlanarLength length_;  // empty: straight
  bool bounded_ = false;
  double x0_ = 0.0, x1_ = 0.0, y0_ = 0.0, y1_ = 0.0;
};

/// How far [m] any curve of planar length s between points at chord distance c can stray from
/// the chord: every point of the curve lies in the ellipse with the chord's ends as foci and
/// major axis s, whose half minor axis is 0.5 sqrt(s^2 - c^2). When the curve is traversed at
/// constant speed in the time the chord takes, the point at time t is within this distance of
/// the chord's point at time t as well (docs/planning.md derives both).
double chordDeviation(double s, double c);

/// A motion cut into pieces whose chords stray at most max_deviation from the curve: the
/// fractions 0 = f_0 < ... < f_n = 1 of the interpolation, the pieces' end states' positions and
/// each piece's deviation bound (chordDeviation of its length and chord).
struct CurvePieces {
  std::vector<double> fractions;
  std::vector<Point2> points;
  std::vector<double> deviations;  ///< per piece (fractions.size() - 1 of them)
};
/// Cuts the motion from s1 to s2 (as si's space interpolates it) into pieces, halving any piece
/// whose deviation bound exceeds max_deviation (> 0 [m]); a straight view gives one piece.
CurvePieces cutCurve(const ompl::base::SpaceInformation& si, const PlaneView& view,
                     const ompl::base::State* s1, const ompl::base::State* s2,
                     double max_deviation);

/// OMPL state validity over an ObstacleField, for any state space with a plane projection
/// (planeProjection by default).
class FieldValidityChecker : public ompl::base::StateValidityChecker,
                             public FieldQueries<ObstacleField> {
 public:
  FieldValidityChecker(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const ObstacleField> field, PlaneProjection projection = {});
  bool isValid(const ompl::base::State* state) const override;
  double clearance(const ompl::base::State* state) const override;

 private:
  PlaneProjection xy_;
};

/// True if every piece of a curved motion stays within the view's plane bounds: each chord's ends
/// lie at least the piece's deviation bound inside them (the bounds are convex, so the chord does,
/// and the curve is within the bound of its chord). A straight motion's ends are its states.
bool piecesInside(const PlaneView& view, const CurvePieces& pieces);

/// OMPL motion validator that checks a whole motion at once along the space's own interpolation,
/// soundly: a straight motion is one swept-disc query; a curved one (Dubins, Reeds-Shepp) is cut
/// into pieces (cutCurve) and each piece's chord is checked with the disc grown by the piece's
/// deviation bound, so a motion whose true swept ego touches an obstacle is never accepted; its
/// pieces must also stay within the space's bounds (piecesInside: a Dubins curve between two
/// states inside the world may loop out of it). The last-valid variant follows the curve.
/// Thread-safe.
class SweptMotionValidator : public ompl::base::MotionValidator,
                             public FieldQueries<ObstacleField> {
 public:
  /// The space's built-in PlaneView (throws InvalidInput for an unknown space: pass a view).
  /// max_deviation [m] > 0: the largest chord deviation of a piece (0: 10% of the radius).
  SweptMotionValidator(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const ObstacleField> field, double max_deviation = 0.0);
  SweptMotionValidator(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const ObstacleField> field, PlaneView view,
                       double max_deviation = 0.0);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  /// True if the curve from s1 to s2 up to fraction f is clear.
  bool curveFree(const ompl::base::State* s1, const ompl::base::State* s2, double f) const;
  PlaneView view_;
  double max_deviation_;
};

}  // namespace obspace::collision
