#include <obspace/collision/collision.hpp>
#include <obspace/collision/dubins.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <utility>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include "shapes.hpp"

namespace obspace::collision {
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

// How deep the plane component `plane` (from planeSpace) sits in space: 0 for the space itself,
// else the first component of each compound level.
int planeDepth(const ob::StateSpace& space, const ob::StateSpace* plane) {
  int depth = 0;
  for (const ob::StateSpace* s = &space; s != plane; ++depth)
    s = s->as<ob::CompoundStateSpace>()->getSubspace(0).get();
  return depth;
}

// The plane component of a state whose plane component sits `depth` compound levels down.
const ob::State* planeState(const ob::State* state, int depth) {
  for (int d = 0; d < depth; ++d)
    state = state->as<ob::CompoundState>()->components[0];
  return state;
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
  const int depth = planeDepth(space, plane);
  return [se2, depth](const ob::State* state) {
    state = planeState(state, depth);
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

// Every part of every space, in order: the union of the parts is the union of the spaces.
std::vector<ConvexPolygon> allParts(const std::vector<ObstacleSpace>& spaces) {
  std::vector<ConvexPolygon> out;
  for (const ObstacleSpace& s : spaces)
    out.insert(out.end(), s.parts().begin(), s.parts().end());
  return out;
}

double cross(const Point2& u, const Point2& v) {
  return u.x() * v.y() - u.y() * v.x();
}

// Squared distance from p to the segment ab.
double pointSegment2(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 d = b - a;
  const double dd = d.squaredNorm();
  const double f = dd > 0.0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (a + f * d - p).squaredNorm();
}

// Squared distance between the segments ab and cd: 0 when they cross.
double segmentSegment2(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) &&
      ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)))
    return 0.0;
  return std::min(std::min(pointSegment2(a, c, d), pointSegment2(b, c, d)),
                  std::min(pointSegment2(c, a, b), pointSegment2(d, a, b)));
}

// True if the segment ab comes within distance r of the convex polygon (counter-clockwise).
bool segmentTouches(const Point2& a, const Point2& b, const std::vector<Point2>& poly, double r) {
  const std::size_t n = poly.size();
  bool inside = true;  // a inside the polygon (then the distance is 0)
  const double r2 = r * r;
  for (std::size_t k = 0; k < n; ++k) {
    const Point2& u = poly[k];
    const Point2& v = poly[(k + 1) % n];
    if (cross(v - u, a - u) < 0.0)
      inside = false;
    if (segmentSegment2(a, b, u, v) <= r2)
      return true;
  }
  return inside;
}

}  // namespace

ObstacleField::ObstacleField(const std::vector<ConvexPolygon>& obstacles, double radius)
    : radius_(checkedRadius(radius)), polygons_(obstacles) {
  std::vector<detail::BoxGrid::Item> items;
  for (const ConvexPolygon& p : polygons_) {
    detail::Box b{p.vertices()[0].x(), p.vertices()[0].y(), p.vertices()[0].x(),
                  p.vertices()[0].y()};
    for (const Point2& v : p.vertices()) {
      b.x0 = std::min(b.x0, v.x()), b.y0 = std::min(b.y0, v.y());
      b.x1 = std::max(b.x1, v.x()), b.y1 = std::max(b.y1, v.y());
    }
    items.push_back({b});
    items.back().id = static_cast<std::uint32_t>(items.size() - 1);
  }
  grid_ = detail::BoxGrid(items);
}

std::size_t ObstacleField::memoryBytes() const {
  std::size_t bytes =
      sizeof(*this) + grid_.memoryBytes() + polygons_.capacity() * sizeof(ConvexPolygon);
  for (const ConvexPolygon& p : polygons_)  // vertices, and one half-plane (3 doubles) an edge
    bytes += p.size() * (sizeof(Point2) + 3 * sizeof(double));
  return bytes;
}

bool ObstacleField::partTouches(std::size_t k, const Point2& a, const Point2& b, double r) const {
  return segmentTouches(a, b, polygons_[k].vertices(), r);
}

ObstacleField::ObstacleField(const std::vector<ObstacleSpace>& obstacles, double radius)
    : ObstacleField(allParts(obstacles), radius) {}

ObstacleField::~ObstacleField() = default;

bool ObstacleField::isFree(const Point2& p) const {
  return isSegmentFree(p, p);
}

bool ObstacleField::isSegmentFree(const Point2& a, const Point2& b, double margin) const {
  if (!(margin >= 0.0) || !a.allFinite() || !b.allFinite())
    throw InvalidInput("segment check needs finite end points and a margin >= 0");
  const double r = radius_ + margin;
  const detail::Box query{std::min(a.x(), b.x()) - r, std::min(a.y(), b.y()) - r,
                          std::max(a.x(), b.x()) + r, std::max(a.y(), b.y()) + r};
  return !grid_.any(query, [&](std::uint32_t k) { return partTouches(k, a, b, r); });
}

double ObstacleField::clearance(const Point2& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const ConvexPolygon& polygon : polygons_)
    best = std::min(best, polygon.distance(p) - radius_);
  return best;
}

PlaneView::PlaneView(const ompl::base::StateSpace& space) : xy_(planeProjection(space)) {
  const ob::StateSpace* plane = planeSpace(space);
  const ob::RealVectorBounds* b = nullptr;
  if (const auto* se2 = dynamic_cast<const ob::SE2StateSpace*>(plane))
    b = &se2->getBounds();
  else if (const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(plane))
    b = &rv->getBounds();
  if (b != nullptr && b->low.size() >= 2) {
    bounded_ = true;
    x0_ = b->low[0], x1_ = b->high[0], y0_ = b->low[1], y1_ = b->high[1];
  }
  if (interpolatesStraightInPlane(space))
    return;
  // Dubins or Reeds-Shepp, alone or as a compound's first component: the plane component's own
  // distance is the length of its curve.
  const int depth = planeDepth(space, plane);
  dubins_ = dynamic_cast<const DubinsSpace*>(plane);
  depth_ = depth;
  length_ = [plane, depth](const ob::State* a, const ob::State* b) {
    return plane->distance(planeState(a, depth), planeState(b, depth));
  };
}

PlaneView::PlaneView(PlaneProjection xy, PlanarLength length)
    : xy_(std::move(xy)), length_(std::move(length)) {
  if (!xy_)
    throw InvalidInput("PlaneView needs a projection");
}

const ompl::base::State* PlaneView::planeStateOf(const ompl::base::State* s) const {
  return planeState(s, depth_);
}

double PlaneView::length(const ompl::base::State* a, const ompl::base::State* b) const {
  return length_ ? length_(a, b) : (xy_(b) - xy_(a)).norm();
}

bool PlaneView::inside(const Point2& p, double margin) const {
  return !bounded_ || (p.x() - margin >= x0_ && p.x() + margin <= x1_ && p.y() - margin >= y0_ &&
                       p.y() + margin <= y1_);
}

bool piecesInside(const PlaneView& view, const CurvePieces& pieces) {
  for (std::size_t k = 0; k + 1 < pieces.points.size(); ++k) {
    if (!view.inside(pieces.points[k], pieces.deviations[k]) ||
        !view.inside(pieces.points[k + 1], pieces.deviations[k]))
      return false;
  }
  return true;
}

double chordDeviation(double s, double c) {
  return 0.5 * std::sqrt(std::max(0.0, s * s - c * c));
}

namespace {

// Pieces of a Dubins path: one per straight segment, and each arc cut into the fewest equal
// pieces whose chordDeviation is within max_deviation (or that are at most 2 max_deviation long,
// whose bound is then within it too). The arcs' points are stepped by one rotation about their
// centre. end: the path's end as the state gives it.
CurvePieces cutDubins(const DubinsCurve& path, const Point2& end, double max_deviation) {
  CurvePieces out;
  const double total = path.length();
  if (!std::isfinite(total))
    throw InvalidInput("cutCurve: the motion's length is not finite");
  Point2 p(path.x, path.y);
  double h = path.heading, s = 0.0;
  out.fractions = {0.0};
  out.points = {p};
  auto push = [&](const Point2& q, double piece) {
    out.deviations.push_back(chordDeviation(piece, (q - out.points.back()).norm()));
    out.fractions.push_back(total > 0.0 ? std::min(1.0, s / total) : 1.0);
    out.points.push_back(q);
  };
  for (int i = 0; i < 3; ++i) {
    const double phi = path.word.lengths[i], len = path.rho * phi;
    if (!(len > 0.0))
      continue;
    if (path.word.turns[i] == DubinsWord::straight) {
      p += len * Point2(std::cos(h), std::sin(h));
      s += len;
      push(p, len);
      continue;
    }
    const double k = path.word.turns[i];  // +1 left, -1 right
    auto bound = [&](int n) {
      return chordDeviation(len / n, 2.0 * path.rho * std::sin(0.5 * phi / n));
    };
    int n = 1;
    while (n < 4096 && bound(n) > max_deviation && len / n > 2.0 * max_deviation)
      ++n;
    const Point2 centre = p + path.rho * k * Point2(-std::sin(h), std::cos(h));
    const Eigen::Rotation2Dd step(k * phi / n);
    Point2 v = p - centre;
    for (int j = 0; j < n; ++j) {
      v = step * v;
      s += len / n;
      push(centre + v, len / n);
    }
    p = out.points.back();
    h += k * phi;
  }
  // Close on the state's own end (rounding aside, the last point is already there).
  if (out.points.size() == 1) {
    out.fractions.push_back(1.0), out.points.push_back(end), out.deviations.push_back(0.0);
  } else {
    out.deviations.back() += (end - out.points.back()).norm();
    out.points.back() = end;
    out.fractions.back() = 1.0;
  }
  return out;
}

}  // namespace

CurvePieces cutCurve(const ompl::base::SpaceInformation& si, const PlaneView& view,
                     const ompl::base::State* s1, const ompl::base::State* s2,
                     double max_deviation) {
  if (!(max_deviation > 0.0))
    throw InvalidInput("cutCurve needs max_deviation > 0");
  CurvePieces out;
  const Point2 a = view.xy(s1), b = view.xy(s2);
  out.fractions = {0.0};
  out.points = {a};
  if (view.straight()) {
    out.fractions.push_back(1.0), out.points.push_back(b), out.deviations.push_back(0.0);
    return out;
  }
  if (view.dubins() != nullptr)
    return cutDubins(view.dubins()->curve(view.planeStateOf(s1), view.planeStateOf(s2)), b,
                     max_deviation);
  const double total = view.length(s1, s2);
  if (!std::isfinite(total))
    throw InvalidInput("cutCurve: the motion's length is not finite");
  // Depth-first halving, kept in order: a piece [f0, f1] is accepted when its deviation bound
  // is small enough; pieces shorter than 2 max_deviation always are, so this ends.
  ob::State* mid = si.allocState();
  struct Piece {
    double f1;
    Point2 p1;
  };
  std::vector<Piece> stack{{1.0, b}};
  while (!stack.empty()) {
    const double f0 = out.fractions.back();
    const Point2 p0 = out.points.back();
    const Piece piece = stack.back();
    const double e = chordDeviation((piece.f1 - f0) * total, (piece.p1 - p0).norm());
    if (e <= max_deviation || (piece.f1 - f0) * total <= 2.0 * max_deviation) {
      out.fractions.push_back(piece.f1), out.points.push_back(piece.p1),
          out.deviations.push_back(e);
      stack.pop_back();
      continue;
    }
    const double fm = 0.5 * (f0 + piece.f1);
    si.getStateSpace()->interpolate(s1, s2, fm, mid);
    stack.push_back({fm, view.xy(mid)});
  }
  si.freeState(mid);
  return out;
}

FieldValidityChecker::FieldValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                           std::shared_ptr<const ObstacleField> field,
                                           PlaneProjection projection)
    : ompl::base::StateValidityChecker(si),
      FieldQueries(std::move(field)),
      xy_(projection ? std::move(projection) : planeProjection(*si->getStateSpace())) {
  specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
}

bool FieldValidityChecker::isValid(const ompl::base::State* state) const {
  countCall();
  return guarded(false, [&] { return si_->satisfiesBounds(state) && field_->isFree(xy_(state)); });
}

double FieldValidityChecker::clearance(const ompl::base::State* state) const {
  return guarded(0.0, [&] { return field_->clearance(xy_(state)); });
}

SweptMotionValidator::SweptMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                           std::shared_ptr<const ObstacleField> field,
                                           double max_deviation)
    : SweptMotionValidator(si, field, PlaneView(*si->getStateSpace()), max_deviation) {}

SweptMotionValidator::SweptMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                           std::shared_ptr<const ObstacleField> field,
                                           PlaneView view, double max_deviation)
    : ompl::base::MotionValidator(si),
      FieldQueries(std::move(field)),
      view_(std::move(view)),
      max_deviation_(max_deviation > 0.0 ? max_deviation : 0.1 * field_->radius()) {}

bool SweptMotionValidator::curveFree(const ompl::base::State* s1, const ompl::base::State* s2,
                                     double f) const {
  if (f >= 1.0) {
    const CurvePieces c = cutCurve(*si_, view_, s1, s2, max_deviation_);
    if (!view_.straight() && !piecesInside(view_, c))
      return false;
    for (std::size_t k = 0; k + 1 < c.points.size(); ++k) {
      if (!field_->isSegmentFree(c.points[k], c.points[k + 1], c.deviations[k]))
        return false;
    }
    return true;
  }
  ob::State* end = si_->allocState();
  si_->getStateSpace()->interpolate(s1, s2, f, end);
  bool free = false;
  try {
    // The prefix of the curve up to f, as the curve from s1 to the state at f: the same curve
    // for straight spaces; for Dubins and Reeds-Shepp the optimal curve to a point on an optimal
    // curve is its prefix.
    free = curveFree(s1, end, 1.0);
  } catch (const InvalidInput&) {  // a prefix the field cannot answer for: not free
  } catch (...) {
    si_->freeState(end);
    throw;  // to checkMotion's guard, which records it
  }
  si_->freeState(end);
  return free;
}

bool SweptMotionValidator::checkMotion(const ompl::base::State* s1,
                                       const ompl::base::State* s2) const {
  countCall();
  const bool ok = guarded(false, [&] { return si_->isValid(s2) && curveFree(s1, s2, 1.0); });
  countMotion(ok, valid_, invalid_);
  return ok;
}

bool SweptMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                       std::pair<ompl::base::State*, double>& last_valid) const {
  if (checkMotion(s1, s2))
    return true;
  const double lo = guarded(0.0, [&] {
    return detail::lastFreeFraction([&](double f) { return curveFree(s1, s2, f); });
  });
  if (last_valid.first)
    si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
  last_valid.second = lo;
  return false;
}

void QueryFault::record(std::exception_ptr e) noexcept {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!first_) {
    first_ = std::move(e);
    raised_.store(true, std::memory_order_release);
  }
}

std::exception_ptr QueryFault::take() noexcept {
  const std::lock_guard<std::mutex> lock(mutex_);
  raised_.store(false, std::memory_order_release);
  return std::exchange(first_, nullptr);
}

namespace {
// The faults of si's checker and validator that are obspace's (others have none).
using FaultPair = std::pair<std::shared_ptr<QueryFault>, std::shared_ptr<QueryFault>>;
FaultPair faultsOf(const ompl::base::SpaceInformation& si) {
  const auto* checker = dynamic_cast<const FaultReporting*>(si.getStateValidityChecker().get());
  const auto* validator = dynamic_cast<const FaultReporting*>(si.getMotionValidator().get());
  return {checker ? checker->sharedFault() : nullptr,
          validator ? validator->sharedFault() : nullptr};
}
}  // namespace

ompl::base::PlannerTerminationCondition faultCondition(const ompl::base::SpaceInformationPtr& si) {
  const FaultPair f = faultsOf(*si);
  return ompl::base::PlannerTerminationCondition(
      [f] { return (f.first && f.first->raised()) || (f.second && f.second->raised()); });
}

std::exception_ptr takeQueryFault(const ompl::base::SpaceInformation& si) {
  const auto [checker, validator] = faultsOf(si);
  std::exception_ptr a = checker ? checker->take() : nullptr;
  std::exception_ptr b = validator ? validator->take() : nullptr;
  return a ? a : b;
}

void rethrowQueryFault(const ompl::base::SpaceInformation& si) {
  if (std::exception_ptr e = takeQueryFault(si))
    std::rethrow_exception(e);
}

namespace {
// OMPL's messages on stderr (stdout carries results); OMPL filters them by its log level.
class StderrOutput final : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel, const char*, int) override {
    std::cerr << "ompl: " << text << '\n';
  }
};
}  // namespace

void sendOmplMessagesToStderr(ompl::msg::LogLevel min_level) {
  static StderrOutput output;
  ompl::msg::useOutputHandler(&output);
  ompl::msg::setLogLevel(min_level);
}

}  // namespace obspace::collision
