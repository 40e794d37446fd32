#include <obspace/collision/collision.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <cmath>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include "shapes.hpp"

namespace obspace::planning {
namespace {

namespace ob = ompl::base;

// The space whose states carry the plane position: the space itself, or a compound's first
// component (recursively); null when there is none.
const ob::StateSpace* planeSpace(const ob::StateSpace& space) {
  if (dynamic_cast<const ob::SE2StateSpace*>(&space) != nullptr)
    return &space;
  if (const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(&space))
    return rv->getDimension() >= 2 ? &space : nullptr;
  if (const auto* c = dynamic_cast<const ob::CompoundStateSpace*>(&space)) {
    if (c->getSubspaceCount() > 0)
      return planeSpace(*c->getSubspace(0));
  }
  return nullptr;
}

PlaneProjection chosen(const ompl::base::SpaceInformationPtr& si, PlaneProjection given) {
  return given ? std::move(given) : planeProjection(*si->getStateSpace());
}

}  // namespace

PlaneProjection planeProjection(const ompl::base::StateSpace& space) {
  const ob::StateSpace* plane = planeSpace(space);
  if (plane == nullptr) {
    throw InvalidInput("state space '" + space.getName() +
                       "' has no built-in plane projection (RealVector of dimension >= 2, SE2, "
                       "Dubins, Reeds-Shepp, or a compound starting with one): pass a projection");
  }
  const bool se2 = dynamic_cast<const ob::SE2StateSpace*>(plane) != nullptr;
  // How deep the plane component sits: 0 for the space itself, else the first component of each
  // compound level.
  int depth = 0;
  for (const ob::StateSpace* s = &space; s != plane; ++depth)
    s = s->as<ob::CompoundStateSpace>()->getSubspace(0).get();
  return [se2, depth](const ob::State* state) {
    for (int d = 0; d < depth; ++d)
      state = state->as<ob::CompoundState>()->components[0];
    if (se2) {
      const auto* v = state->as<ob::SE2StateSpace::StateType>();
      return Point2(v->getX(), v->getY());
    }
    const auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    return Point2(v->values[0], v->values[1]);
  };
}

bool interpolatesStraightInPlane(const ompl::base::StateSpace& space) {
  if (dynamic_cast<const ob::DubinsStateSpace*>(&space) != nullptr ||
      dynamic_cast<const ob::ReedsSheppStateSpace*>(&space) != nullptr)
    return false;
  if (dynamic_cast<const ob::SE2StateSpace*>(&space) != nullptr ||
      dynamic_cast<const ob::RealVectorStateSpace*>(&space) != nullptr)
    return true;
  if (const auto* c = dynamic_cast<const ob::CompoundStateSpace*>(&space))
    return c->getSubspaceCount() > 0 && interpolatesStraightInPlane(*c->getSubspace(0));
  return false;
}

std::shared_ptr<fcl::Convexd> makePrism(const ConvexPolygon& polygon, double z0, double z1) {
  if (!(z1 > z0))
    throw InvalidInput("prism needs z1 > z0");
  const auto& p = polygon.vertices();
  const int n = static_cast<int>(p.size());
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const Point2& v : p)
    vertices->emplace_back(v.x(), v.y(), z1);  // top: 0..n-1
  for (const Point2& v : p)
    vertices->emplace_back(v.x(), v.y(), z0);  // bottom: n..2n-1
  return std::make_shared<fcl::Convexd>(vertices, n + 2, detail::prismFaces(n),
                                        /*throw_if_invalid=*/true);
}

BroadPhase::BroadPhase(const std::vector<std::shared_ptr<fcl::CollisionGeometryd>>& shapes)
    : manager_(std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>()) {
  for (const auto& shape : shapes) {
    objects_.push_back(std::make_unique<fcl::CollisionObjectd>(shape));
    objects_.back()->computeAABB();
    manager_->registerObject(objects_.back().get());
  }
  manager_->setup();
}

BroadPhase::~BroadPhase() = default;

bool BroadPhase::hits(fcl::CollisionObjectd& query) const {
  if (objects_.empty())
    return false;
  query.computeAABB();
  fcl::DefaultCollisionData<double> data;
  manager_->collide(&query, &data, fcl::DefaultCollisionFunction<double>);
  return data.result.isCollision();
}

namespace {

// The field's radius, checked before any shape is built.
double checkedRadius(double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw InvalidInput("separation radius must be > 0");
  return radius;
}

std::vector<std::shared_ptr<fcl::CollisionGeometryd>> prisms(
    const std::vector<ConvexPolygon>& polygons) {
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> out;
  for (const ConvexPolygon& p : polygons)
    out.push_back(makePrism(p));
  return out;
}

// Every part of every space, in order: the union of the prisms is the union of the spaces.
std::vector<ConvexPolygon> allParts(const std::vector<ObstacleSpace>& spaces) {
  std::vector<ConvexPolygon> out;
  for (const ObstacleSpace& s : spaces)
    out.insert(out.end(), s.parts().begin(), s.parts().end());
  return out;
}

}  // namespace

ObstacleField::ObstacleField(const std::vector<ConvexPolygon>& obstacles, double radius)
    : radius_(checkedRadius(radius)), polygons_(obstacles), shapes_(prisms(obstacles)) {}

ObstacleField::ObstacleField(const std::vector<ObstacleSpace>& obstacles, double radius)
    : ObstacleField(allParts(obstacles), radius) {}

ObstacleField::~ObstacleField() = default;

bool ObstacleField::isFree(const Point2& p) const {
  fcl::CollisionObjectd ego(std::make_shared<fcl::Cylinderd>(radius_, 2.0),
                            fcl::Transform3d(Eigen::Translation3d(p.x(), p.y(), 0.0)));
  return !shapes_.hits(ego);
}

bool ObstacleField::isSegmentFree(const Point2& a, const Point2& b) const {
  std::vector<Point2> pts = detail::discPolygon(a, radius_);
  const std::vector<Point2> end = detail::discPolygon(b, radius_);
  pts.insert(pts.end(), end.begin(), end.end());
  fcl::CollisionObjectd swept(makePrism(ConvexPolygon::convexHull(pts), -1.0, 1.0));
  return !shapes_.hits(swept);
}

double ObstacleField::clearance(const Point2& p) const {
  // fcl::distance between the ego cylinder and each prism. Debian's FCL with libccd needs a tight
  // distance_tolerance to be accurate (../shared/DEPENDENCIES.md: worst error 2e-6 at 1e-10).
  const fcl::CollisionObjectd ego(std::make_shared<fcl::Cylinderd>(radius_, 2.0),
                                  fcl::Transform3d(Eigen::Translation3d(p.x(), p.y(), 0.0)));
  fcl::DistanceRequestd request;
  request.distance_tolerance = 1e-10;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    fcl::DistanceResultd result;
    fcl::distance(&ego, &shapes_.object(k), request, result);
    if (result.min_distance < 0.0) {
      // Overlap (FCL's unsigned distance says -1): the exact 2-D value instead, the distance from
      // p to the polygon minus the radius (-radius when p is inside).
      best = std::min(best, polygons_[k].distance(p) - radius_);
    } else {
      best = std::min(best, result.min_distance);
    }
  }
  return best;
}

FieldValidityChecker::FieldValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                           std::shared_ptr<const ObstacleField> field,
                                           PlaneProjection projection)
    : ompl::base::StateValidityChecker(si),
      FieldQueries(std::move(field)),
      xy_(chosen(si, std::move(projection))) {
  specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
}

bool FieldValidityChecker::isValid(const ompl::base::State* state) const {
  countCall();
  try {
    return si_->satisfiesBounds(state) && field_->isFree(xy_(state));
  } catch (...) {
    return false;
  }
}

double FieldValidityChecker::clearance(const ompl::base::State* state) const {
  try {
    return field_->clearance(xy_(state));
  } catch (...) {
    return 0.0;
  }
}

SweptMotionValidator::SweptMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                           std::shared_ptr<const ObstacleField> field,
                                           PlaneProjection projection)
    : ompl::base::MotionValidator(si), FieldQueries(std::move(field)), xy_(chosen(si, projection)) {
  if (!projection && !interpolatesStraightInPlane(*si->getStateSpace())) {
    throw InvalidInput("SweptMotionValidator checks straight segments; state space '" +
                       si->getStateSpace()->getName() +
                       "' interpolates along curves (Dubins, Reeds-Shepp): its motions would be "
                       "checked unsoundly");
  }
}

bool SweptMotionValidator::checkMotion(const ompl::base::State* s1,
                                       const ompl::base::State* s2) const {
  countCall();
  bool ok = false;
  try {
    ok = si_->isValid(s2) && field_->isSegmentFree(xy_(s1), xy_(s2));
  } catch (...) {
    ok = false;
  }
  if (!ok)
    ++invalid_;
  else
    ++valid_;
  return ok;
}

bool SweptMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                       std::pair<ompl::base::State*, double>& last_valid) const {
  if (checkMotion(s1, s2))
    return true;
  const Point2 a = xy_(s1), b = xy_(s2);
  const double lo =
      detail::lastFreeFraction([&](double f) { return field_->isSegmentFree(a, a + f * (b - a)); });
  if (last_valid.first)
    si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
  last_valid.second = lo;
  return false;
}

}  // namespace obspace::planning
