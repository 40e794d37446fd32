#include <obspace/collision/collision.hpp>
#include <obspace/collision/spacetime.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <ompl/base/SpaceInformation.h>

#include "shapes.hpp"

namespace obspace::planning {
namespace {

using fcl::Vector3d;

// Strict convex hull (collinear points dropped) of the 2-D points, as indices, counter-clockwise.
std::vector<int> hull2dIndices(const std::vector<Point2>& p, double tol) {
  std::vector<int> idx(p.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) {
    return p[a].x() < p[b].x() || (p[a].x() == p[b].x() && p[a].y() < p[b].y());
  });
  auto cross = [&](int o, int a, int b) {
    const Point2 u = p[a] - p[o], v = p[b] - p[o];
    return u.x() * v.y() - u.y() * v.x();
  };
  std::vector<int> h(2 * idx.size());
  std::size_t k = 0;
  for (int i : idx) {  // lower chain
    while (k >= 2 && cross(h[k - 2], h[k - 1], i) <= tol)
      --k;
    h[k++] = i;
  }
  for (std::size_t j = idx.size() - 1, lower = k + 1; j-- > 0;) {  // upper chain
    const int i = idx[j];
    while (k >= lower && cross(h[k - 2], h[k - 1], i) <= tol)
      --k;
    h[k++] = i;
  }
  h.resize(k > 1 ? k - 1 : k);
  return h;
}

}  // namespace

std::shared_ptr<fcl::Convexd> convexHull3d(const std::vector<Vector3d>& input) {
  // A brute-force hull: every plane through three points with all points on one side is a face
  // plane; each face is the 2-D hull of the points on its plane. O(n^4), for the few dozen points
  // of two slices, built once per scene.
  if (input.size() < 4)
    throw InvalidInput("3-D hull needs at least 4 points");
  Vector3d lo = input[0], hi = input[0];
  for (const Vector3d& p : input) {
    if (!p.allFinite())
      throw InvalidInput("3-D hull: non-finite point");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).norm();
  const double tol = 1e-9 * std::max(extent, 1e-300);
  std::vector<Vector3d> pts;
  for (const Vector3d& p : input) {
    if (std::none_of(pts.begin(), pts.end(),
                     [&](const Vector3d& q) { return (p - q).norm() <= tol; }))
      pts.push_back(p);
  }
  const int n = static_cast<int>(pts.size());
  struct Plane {
    Vector3d normal;
    double offset;
  };
  std::vector<Plane> planes;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int k = j + 1; k < n; ++k) {
        Vector3d normal = (pts[j] - pts[i]).cross(pts[k] - pts[i]);
        const double len = normal.norm();
        if (len <= 1e-12 * extent * extent)
          continue;
        normal /= len;
        double offset = normal.dot(pts[i]);
        double above = -std::numeric_limits<double>::infinity(), below = -above;
        for (const Vector3d& p : pts) {
          const double d = normal.dot(p) - offset;
          above = std::max(above, d);
          below = std::min(below, d);
        }
        if (above > tol && below < -tol)
          continue;  // points on both sides: not a face plane
        if (above > tol) {
          normal = -normal;
          offset = -offset;
        }
        const bool known = std::any_of(planes.begin(), planes.end(), [&](const Plane& q) {
          return (q.normal - normal).norm() < 1e-7 && std::abs(q.offset - offset) <= 10.0 * tol;
        });
        if (!known)
          planes.push_back({normal, offset});
      }
    }
  }
  if (planes.size() < 4)
    throw InvalidInput("3-D hull: the points do not span a volume");
  std::vector<int> used(static_cast<std::size_t>(n), -1);
  auto vertices = std::make_shared<std::vector<Vector3d>>();
  auto faces = std::make_shared<std::vector<int>>();
  for (const Plane& plane : planes) {
    // Basis (u, v) of the plane with u x v = normal: counter-clockwise in (u, v) is
    // counter-clockwise seen from outside.
    const Vector3d any = std::abs(plane.normal.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
    const Vector3d u = plane.normal.cross(any).normalized();
    const Vector3d v = plane.normal.cross(u);
    std::vector<int> members;
    std::vector<Point2> flat;
    for (int i = 0; i < n; ++i) {
      if (std::abs(plane.normal.dot(pts[i]) - plane.offset) <= 10.0 * tol) {
        members.push_back(i);
        flat.emplace_back(u.dot(pts[i]), v.dot(pts[i]));
      }
    }
    const std::vector<int> ring = hull2dIndices(flat, 1e-12 * extent * extent);
    if (ring.size() < 3)
      continue;
    faces->push_back(static_cast<int>(ring.size()));
    for (int r : ring) {
      int& id = used[static_cast<std::size_t>(members[static_cast<std::size_t>(r)])];
      if (id < 0) {
        id = static_cast<int>(vertices->size());
        vertices->push_back(pts[static_cast<std::size_t>(members[static_cast<std::size_t>(r)])]);
      }
      faces->push_back(id);
    }
  }
  int face_count = 0;
  for (std::size_t f = 0; f < faces->size(); f += static_cast<std::size_t>((*faces)[f]) + 1)
    ++face_count;
  try {
    return std::make_shared<fcl::Convexd>(vertices, face_count, faces, /*throw_if_invalid=*/true);
  } catch (const std::exception& e) {
    throw InvalidInput(std::string("3-D hull is not a closed mesh: ") + e.what());
  }
}

std::shared_ptr<fcl::Convexd> makeSliceHull(const ConvexPolygon& a, double za,
                                            const ConvexPolygon& b, double zb) {
  if (!(zb > za))
    throw InvalidInput("slice hull needs zb > za");
  std::vector<Vector3d> pts;
  for (const Point2& v : a.vertices())
    pts.emplace_back(v.x(), v.y(), za);
  for (const Point2& v : b.vertices())
    pts.emplace_back(v.x(), v.y(), zb);
  return convexHull3d(pts);
}

ConvexPolygon sliceCrossSection(const ConvexPolygon& a, const ConvexPolygon& b, double f) {
  f = std::clamp(f, 0.0, 1.0);
  std::vector<Point2> sums;
  for (const Point2& p : a.vertices()) {
    for (const Point2& q : b.vertices())
      sums.push_back((1.0 - f) * p + f * q);
  }
  return ConvexPolygon::convexHull(sums);
}

namespace {

// The field's FCL shapes, after checking its arguments: one tube per pair of consecutive slices of
// a moving obstacle, one prism over all time for a static one.
using SliceMatches = std::vector<std::vector<std::vector<std::pair<std::size_t, std::size_t>>>>;

// matchParts of every pair of consecutive slices of every obstacle.
SliceMatches allMatches(const std::vector<MovingObstacle>& obstacles) {
  SliceMatches out(obstacles.size());
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    const std::vector<ObstacleSpace>& s = obstacles[o].spaces;
    for (std::size_t k = 0; k + 1 < s.size(); ++k)
      out[o].push_back(matchParts(s[k], s[k + 1]));
  }
  return out;
}

std::vector<std::shared_ptr<fcl::CollisionGeometryd>> tubes(
    const std::vector<MovingObstacle>& obstacles, const SliceMatches& matches, double radius,
    double time_scale, double horizon) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw InvalidInput("separation radius must be > 0");
  if (!(time_scale > 0.0) || !std::isfinite(time_scale))
    throw InvalidInput("time scale must be > 0");
  if (!(horizon > 0.0) || !std::isfinite(horizon))
    throw InvalidInput("planning horizon must be > 0");
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> shapes;
  // Static obstacles span a little beyond [0, horizon] so boundary times are covered.
  const double z0 = -time_scale * horizon, z1 = 2.0 * time_scale * horizon;
  for (std::size_t n = 0; n < obstacles.size(); ++n) {
    const MovingObstacle& o = obstacles[n];
    if (o.spaces.empty() || o.spaces.size() != std::max<std::size_t>(o.times.size(), 1))
      throw InvalidInput("moving obstacle: one space per time needed");
    if (o.spaces.size() == 1) {
      for (const ConvexPolygon& part : o.spaces[0].parts())
        shapes.push_back(makePrism(part, z0, z1));
      continue;
    }
    for (std::size_t k = 0; k + 1 < o.times.size(); ++k) {
      if (!(o.times[k + 1] > o.times[k]))
        throw InvalidInput("moving obstacle: times must increase");
    }
    if (o.times.front() > 0.0 || o.times.back() < horizon)
      throw InvalidInput("moving obstacle: its times must cover [0, horizon]");
    for (std::size_t k = 0; k + 1 < o.times.size(); ++k) {
      for (const auto& [i, j] : matches[n][k]) {
        shapes.push_back(makeSliceHull(o.spaces[k].parts()[i], o.times[k] * time_scale,
                                       o.spaces[k + 1].parts()[j], o.times[k + 1] * time_scale));
      }
    }
  }
  return shapes;
}

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> matchParts(const ObstacleSpace& a,
                                                            const ObstacleSpace& b) {
  auto nearest = [](const Point2& c, const ObstacleSpace& s) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < s.size(); ++k) {
      if ((s.parts()[k].centroid() - c).squaredNorm() <
          (s.parts()[best].centroid() - c).squaredNorm())
        best = k;
    }
    return best;
  };
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < a.size(); ++i)
    pairs.emplace_back(i, nearest(a.parts()[i].centroid(), b));
  for (std::size_t j = 0; j < b.size(); ++j)
    pairs.emplace_back(nearest(b.parts()[j].centroid(), a), j);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

SpaceTimeField::SpaceTimeField(const std::vector<MovingObstacle>& obstacles, double radius,
                               double time_scale, double horizon)
    : radius_(radius),
      time_scale_(time_scale),
      horizon_(horizon),
      obstacles_(obstacles),
      matches_(allMatches(obstacles)),
      shapes_(tubes(obstacles, matches_, radius, time_scale, horizon)) {}

SpaceTimeField::~SpaceTimeField() = default;

bool SpaceTimeField::isFree(const Point2& p, double t) const {
  // The disc at one instant: a cylinder one millisecond thick.
  const double thickness = 1e-3 * time_scale_;
  fcl::CollisionObjectd ego(std::make_shared<fcl::Cylinderd>(radius_, thickness),
                            fcl::Transform3d(Eigen::Translation3d(p.x(), p.y(), t * time_scale_)));
  return !shapes_.hits(ego);
}

bool SpaceTimeField::isSegmentFree(const Point2& a, double ta, const Point2& b, double tb) const {
  if (!(tb > ta))
    throw InvalidInput("space-time segment must go forward in time");
  fcl::CollisionObjectd swept(
      detail::makeSweptDisc(a, ta * time_scale_, b, tb * time_scale_, radius_));
  return !shapes_.hits(swept);
}

std::vector<ObstacleSpace> SpaceTimeField::crossSections(double t) const {
  std::vector<ObstacleSpace> out;
  for (std::size_t n = 0; n < obstacles_.size(); ++n) {
    const MovingObstacle& o = obstacles_[n];
    if (o.spaces.size() == 1) {
      out.push_back(o.spaces[0]);
      continue;
    }
    const auto it = std::upper_bound(o.times.begin(), o.times.end(), t);
    const std::size_t k = std::clamp<std::size_t>(static_cast<std::size_t>(it - o.times.begin()), 1,
                                                  o.times.size() - 1);
    const double f = (t - o.times[k - 1]) / (o.times[k] - o.times[k - 1]);
    std::vector<ConvexPolygon> parts;
    for (const auto& [i, j] : matches_[n][k - 1])
      parts.push_back(sliceCrossSection(o.spaces[k - 1].parts()[i], o.spaces[k].parts()[j], f));
    out.emplace_back(std::move(parts));
  }
  return out;
}

double SpaceTimeField::clearance(const Point2& p, double t) const {
  double best = std::numeric_limits<double>::infinity();
  for (const ObstacleSpace& c : crossSections(t))
    best = std::min(best, c.distance(p) - radius_);
  return best;
}

SpaceTimeStateSpace::SpaceTimeStateSpace(double x0, double x1, double y0, double y1, double horizon,
                                         double speed, double time_weight)
    : ompl::base::RealVectorStateSpace(3), speed_(speed), weight_(time_weight * speed) {
  if (!(x1 > x0) || !(y1 > y0) || !(horizon > 0.0) || !(speed > 0.0) || !(time_weight > 0.0))
    throw InvalidInput(
        "space-time bounds need x1 > x0, y1 > y0, horizon > 0, speed > 0 and time_weight > 0");
  setName("SpaceTime");
  ompl::base::RealVectorBounds bounds(3);
  bounds.setLow(0, x0), bounds.setHigh(0, x1);
  bounds.setLow(1, y0), bounds.setHigh(1, y1);
  bounds.setLow(2, 0.0), bounds.setHigh(2, horizon);
  setBounds(bounds);
}

double SpaceTimeStateSpace::distance(const ompl::base::State* a, const ompl::base::State* b) const {
  const double* u = a->as<StateType>()->values;
  const double* v = b->as<StateType>()->values;
  const double dx = u[0] - v[0], dy = u[1] - v[1], dt = weight_ * (u[2] - v[2]);
  return std::sqrt(dx * dx + dy * dy + dt * dt);
}

double SpaceTimeStateSpace::getMaximumExtent() const {
  const auto& b = getBounds();
  const double dx = b.high[0] - b.low[0], dy = b.high[1] - b.low[1];
  const double dt = weight_ * (b.high[2] - b.low[2]);
  return std::sqrt(dx * dx + dy * dy + dt * dt);
}

std::uint32_t SeedSequence::next() {
  std::uint64_t x = seed_.load() * 0x9e3779b97f4a7c15ULL + (count_++ + 1) * 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 31;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 29;
  // OMPL warns on a zero seed.
  return static_cast<std::uint32_t>(x) | 1u;
}

SpaceTimeSampler::SpaceTimeSampler(const ompl::base::StateSpace* space, const Point2& start,
                                   const Point2& goal, std::uint32_t seed)
    : ompl::base::StateSampler(space), start_(start), goal_(goal) {
  rng_.setLocalSeed(seed);
}

void SpaceTimeSampler::sampleUniform(ompl::base::State* state) {
  const auto* st = static_cast<const SpaceTimeStateSpace*>(space_);
  const auto& b = st->getBounds();
  double* v = state->as<SpaceTimeStateSpace::StateType>()->values;
  for (int attempt = 0; attempt < 64; ++attempt) {
    v[0] = rng_.uniformReal(b.low[0], b.high[0]);
    v[1] = rng_.uniformReal(b.low[1], b.high[1]);
    const Point2 p(v[0], v[1]);
    const double earliest = (p - start_).norm() / st->speed();
    const double latest = b.high[2] - (goal_ - p).norm() / st->speed();
    if (earliest <= latest) {
      v[2] = rng_.uniformReal(earliest, latest);
      return;
    }
  }
  v[2] = rng_.uniformReal(b.low[2], b.high[2]);  // no reachable window found: plain uniform
}

void SpaceTimeSampler::sampleUniformNear(ompl::base::State* state, const ompl::base::State* near,
                                         double distance) {
  const auto* st = static_cast<const SpaceTimeStateSpace*>(space_);
  const double* c = near->as<SpaceTimeStateSpace::StateType>()->values;
  double* v = state->as<SpaceTimeStateSpace::StateType>()->values;
  v[0] = rng_.uniformReal(c[0] - distance, c[0] + distance);
  v[1] = rng_.uniformReal(c[1] - distance, c[1] + distance);
  v[2] = rng_.uniformReal(c[2] - distance / st->speed(), c[2] + distance / st->speed());
  space_->enforceBounds(state);
}

void SpaceTimeSampler::sampleGaussian(ompl::base::State* state, const ompl::base::State* mean,
                                      double stdDev) {
  const auto* st = static_cast<const SpaceTimeStateSpace*>(space_);
  const double* c = mean->as<SpaceTimeStateSpace::StateType>()->values;
  double* v = state->as<SpaceTimeStateSpace::StateType>()->values;
  v[0] = rng_.gaussian(c[0], stdDev);
  v[1] = rng_.gaussian(c[1], stdDev);
  v[2] = rng_.gaussian(c[2], stdDev / st->speed());
  space_->enforceBounds(state);
}

SpaceTimeGoal::SpaceTimeGoal(const ompl::base::SpaceInformationPtr& si, const Point2& start,
                             const Point2& goal, double tolerance,
                             std::shared_ptr<SeedSequence> seeds)
    : ompl::base::GoalSampleableRegion(si), start_(start), goal_(goal), seeds_(std::move(seeds)) {
  setThreshold(tolerance);
  reseed();
}

void SpaceTimeGoal::reseed() {
  rng_.setLocalSeed(seeds_->next());
}

double SpaceTimeGoal::distanceGoal(const ompl::base::State* state) const {
  const double* v = state->as<SpaceTimeStateSpace::StateType>()->values;
  return (Point2(v[0], v[1]) - goal_).norm();
}

void SpaceTimeGoal::sampleGoal(ompl::base::State* state) const {
  const auto* st = si_->getStateSpace()->as<SpaceTimeStateSpace>();
  double* v = state->as<SpaceTimeStateSpace::StateType>()->values;
  const double horizon = st->getBounds().high[2];
  const double earliest = std::min((goal_ - start_).norm() / st->speed(), horizon);
  v[0] = goal_.x();
  v[1] = goal_.y();
  v[2] = rng_.uniformReal(earliest, horizon);
}

unsigned int SpaceTimeGoal::maxSampleCount() const {
  return std::numeric_limits<unsigned int>::max();
}

SpaceTimeValidityChecker::SpaceTimeValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<const SpaceTimeField> field)
    : ompl::base::StateValidityChecker(si), FieldQueries(std::move(field)) {
  specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
}

bool SpaceTimeValidityChecker::isValid(const ompl::base::State* state) const {
  countCall();
  try {
    const double* v = state->as<SpaceTimeStateSpace::StateType>()->values;
    return si_->satisfiesBounds(state) && field_->isFree(Point2(v[0], v[1]), v[2]);
  } catch (...) {
    return false;
  }
}

double SpaceTimeValidityChecker::clearance(const ompl::base::State* state) const {
  try {
    const double* v = state->as<SpaceTimeStateSpace::StateType>()->values;
    return field_->clearance(Point2(v[0], v[1]), v[2]);
  } catch (...) {
    return 0.0;
  }
}

SpaceTimeMotionValidator::SpaceTimeMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<const SpaceTimeField> field,
                                                   double speed)
    : ompl::base::MotionValidator(si), FieldQueries(std::move(field)), speed_(speed) {}

bool SpaceTimeMotionValidator::feasible(const ompl::base::State* s1,
                                        const ompl::base::State* s2) const {
  const double* a = s1->as<SpaceTimeStateSpace::StateType>()->values;
  const double* b = s2->as<SpaceTimeStateSpace::StateType>()->values;
  const double dt = b[2] - a[2];
  if (!(dt > 0.0))
    return false;
  const double d = std::hypot(b[0] - a[0], b[1] - a[1]);
  return d <= speed_ * dt * (1.0 + 1e-9);
}

bool SpaceTimeMotionValidator::checkMotion(const ompl::base::State* s1,
                                           const ompl::base::State* s2) const {
  countCall();
  bool ok = false;
  try {
    const double* a = s1->as<SpaceTimeStateSpace::StateType>()->values;
    const double* b = s2->as<SpaceTimeStateSpace::StateType>()->values;
    ok = feasible(s1, s2) && si_->isValid(s2) &&
         field_->isSegmentFree(Point2(a[0], a[1]), a[2], Point2(b[0], b[1]), b[2]);
  } catch (...) {
    ok = false;
  }
  ok ? ++valid_ : ++invalid_;
  return ok;
}

bool SpaceTimeMotionValidator::checkMotion(
    const ompl::base::State* s1, const ompl::base::State* s2,
    std::pair<ompl::base::State*, double>& last_valid) const {
  if (checkMotion(s1, s2))
    return true;
  // Infeasible in time or speed: no part of the motion is usable.
  double lo = 0.0;
  if (feasible(s1, s2)) {
    // Bisect the largest free leading fraction of the segment.
    const double* a = s1->as<SpaceTimeStateSpace::StateType>()->values;
    const double* b = s2->as<SpaceTimeStateSpace::StateType>()->values;
    const Point2 pa(a[0], a[1]), pb(b[0], b[1]);
    lo = detail::lastFreeFraction([&](double f) {
      return field_->isSegmentFree(pa, a[2], pa + f * (pb - pa), a[2] + f * (b[2] - a[2]));
    });
  }
  if (last_valid.first)
    si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
  last_valid.second = lo;
  return false;
}

}  // namespace obspace::planning
