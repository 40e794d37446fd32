#pragma once
/// \file
/// Obstacle spaces as an FCL collision layer for OMPL: polygons become FCL convex prisms, the ego
/// an FCL cylinder whose radius is the required separation, and OMPL validity checking runs on
/// them. Planar planning in (x, y) [m], world frame; prisms span z in [-1, 1] m.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <fcl/fcl.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/StateSpace.h>
#include <ompl/base/StateValidityChecker.h>

#include <obspace/obstacle_space/space.hpp>

namespace obspace::planning {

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

/// Static obstacle spaces in an FCL broad-phase manager, with the ego's separation radius.
///
/// const methods are thread-safe: queries use per-call objects and the manager's const queries.
class ObstacleField {
 public:
  /// radius: required separation [m], > 0.
  ObstacleField(const std::vector<ConvexPolygon>& obstacles, double radius);
  /// Obstacle spaces of one or more parts: every part is one FCL convex prism.
  ObstacleField(const std::vector<ObstacleSpace>& obstacles, double radius);
  ~ObstacleField();
  /// True if a disc of the separation radius at p is clear of every obstacle.
  bool isFree(const Point2& p) const;
  /// True if the disc swept from a to b (the convex hull of the end discs, an FCL convex shape)
  /// is clear of every obstacle.
  bool isSegmentFree(const Point2& a, const Point2& b) const;
  /// Distance [m] from p to the nearest obstacle, minus the radius (negative: inside).
  double clearance(const Point2& p) const;
  double radius() const { return radius_; }

 private:
  double radius_;
  std::vector<ConvexPolygon> polygons_;
  BroadPhase shapes_;
};

/// What the OMPL checkers and validators of a field share: the field they query, swappable
/// between planning runs (never during one), and a thread-safe count of their calls.
template <typename Field>
class FieldQueries {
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
  std::shared_ptr<const Field> field_;

 private:
  mutable std::atomic<std::uint64_t> calls_{0};
};

/// Maps an OMPL state to its position in the plane (x, y) [m].
using PlaneProjection = std::function<Point2(const ompl::base::State*)>;

/// The built-in projection for a state space: RealVectorStateSpace of dimension >= 2 (its first
/// two coordinates), SE2StateSpace and its subclasses (Dubins, Reeds-Shepp: x, y), or a compound
/// space whose first component is one of those. Throws InvalidInput naming the space otherwise
/// (pass your own projection then), so a state is never cast to the wrong type.
PlaneProjection planeProjection(const ompl::base::StateSpace& space);

/// True if the space's own interpolation between two states moves straight in the plane
/// (RealVector, SE2, or a compound whose first component is one), so a chord check is exact.
/// Dubins and Reeds-Shepp curves are not.
bool interpolatesStraightInPlane(const ompl::base::StateSpace& space);

/// OMPL state validity over an ObstacleField, for any state space with a plane projection
/// (planeProjection by default).
/// An exception from FCL's narrowphase counts as not valid and never escapes.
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

/// OMPL motion validator that checks a whole straight segment at once (the swept ego), not
/// sampled states. Sound only where the space interpolates straight in the plane: a Dubins or
/// Reeds-Shepp space is refused at construction (InvalidInput), as is a space without a plane
/// projection unless one is given (a given projection asserts straight interpolation).
class SweptMotionValidator : public ompl::base::MotionValidator,
                             public FieldQueries<ObstacleField> {
 public:
  SweptMotionValidator(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const ObstacleField> field, PlaneProjection projection = {});
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  PlaneProjection xy_;
};

}  // namespace obspace::planning
