#include <obspace/collision/collision.hpp>
#include <obspace/collision/dubins.hpp>
#include <obspace/collision/spacetime.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <string>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/spaces/TimeStateSpace.h>

#include "shapes.hpp"

namespace obspace::collision {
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

// The input's distinct points (closer than tol counts as one), with its extent and tolerance.
struct HullPoints {
  std::vector<Vector3d> pts;
  double extent = 0.0, tol = 0.0;
};

HullPoints distinctPoints(const std::vector<Vector3d>& input) {
  if (input.size() < 4)
    throw InvalidInput("3-D hull needs at least 4 points");
  Vector3d lo = input[0], hi = input[0];
  for (const Vector3d& p : input) {
    if (!p.allFinite())
      throw InvalidInput("3-D hull: non-finite point");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  HullPoints h;
  h.extent = (hi - lo).norm();
  h.tol = 1e-9 * std::max(h.extent, 1e-300);
  for (const Vector3d& p : input) {
    if (std::none_of(h.pts.begin(), h.pts.end(),
                     [&](const Vector3d& q) { return (p - q).norm() <= h.tol; }))
      h.pts.push_back(p);
  }
  return h;
}

struct Plane {
  Vector3d normal;
  double offset;
};

// Every plane through three points with all points on one side, outward, each once.
std::vector<Plane> facePlanes(const HullPoints& h) {
  const std::vector<Vector3d>& pts = h.pts;
  const int n = static_cast<int>(pts.size());
  std::vector<Plane> planes;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int k = j + 1; k < n; ++k) {
        Vector3d normal = (pts[j] - pts[i]).cross(pts[k] - pts[i]);
        const double len = normal.norm();
        if (len <= 1e-12 * h.extent * h.extent)
          continue;
        normal /= len;
        double offset = normal.dot(pts[i]);
        double above = -std::numeric_limits<double>::infinity(), below = -above;
        for (const Vector3d& p : pts) {
          const double d = normal.dot(p) - offset;
          above = std::max(above, d);
          below = std::min(below, d);
        }
        if (above > h.tol && below < -h.tol)
          continue;  // points on both sides: not a face plane
        if (above > h.tol) {
          normal = -normal;
          offset = -offset;
        }
        const bool known = std::any_of(planes.begin(), planes.end(), [&](const Plane& q) {
          return (q.normal - normal).norm() < 1e-7 && std::abs(q.offset - offset) <= 10.0 * h.tol;
        });
        if (!known)
          planes.push_back({normal, offset});
      }
    }
  }
  return planes;
}

// The points on a plane as a counter-clockwise ring seen from outside (indices into h.pts).
std::vector<int> faceRing(const HullPoints& h, const Plane& plane) {
  // Basis (u, v) of the plane with u x v = normal: counter-clockwise in (u, v) is
  // counter-clockwise seen from outside.
  const Vector3d any = std::abs(plane.normal.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d u = plane.normal.cross(any).normalized();
  const Vector3d v = plane.normal.cross(u);
  std::vector<int> members;
  std::vector<Point2> flat;
  for (int i = 0; i < static_cast<int>(h.pts.size()); ++i) {
    if (std::abs(plane.normal.dot(h.pts[i]) - plane.offset) <= 10.0 * h.tol) {
      members.push_back(i);
      flat.emplace_back(u.dot(h.pts[i]), v.dot(h.pts[i]));
    }
  }
  std::vector<int> ring;
  for (int r : hull2dIndices(flat, 1e-12 * h.extent * h.extent))
    ring.push_back(members[static_cast<std::size_t>(r)]);
  return ring;
}

}  // namespace

std::shared_ptr<fcl::Convexd> convexHull3d(const std::vector<Vector3d>& input) {
  // A brute-force hull: every plane through three points with all points on one side is a face
  // plane; each face is the 2-D hull of the points on its plane. O(n^4), for the few dozen points
  // of two slices, built once per scene.
  const HullPoints h = distinctPoints(input);
  const std::vector<Plane> planes = facePlanes(h);
  if (planes.size() < 4)
    throw InvalidInput("3-D hull: the points do not span a volume");
  std::vector<int> used(h.pts.size(), -1);
  auto vertices = std::make_shared<std::vector<Vector3d>>();
  auto faces = std::make_shared<std::vector<int>>();
  int face_count = 0;
  for (const Plane& plane : planes) {
    const std::vector<int> ring = faceRing(h, plane);
    if (ring.size() < 3)
      continue;
    ++face_count;
    faces->push_back(static_cast<int>(ring.size()));
    for (int i : ring) {
      int& id = used[static_cast<std::size_t>(i)];
      if (id < 0) {
        id = static_cast<int>(vertices->size());
        vertices->push_back(h.pts[static_cast<std::size_t>(i)]);
      }
      faces->push_back(id);
    }
  }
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

// The field's tubes, after checking its arguments: one per matched pair of parts of consecutive
// slices of a moving obstacle, one over all time per part of a static one.
std::vector<TubeSpec> tubes(const std::vector<MovingObstacle>& obstacles,
                            const SliceMatches& matches, double radius, double time_scale,
                            double horizon) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw InvalidInput("separation radius must be > 0");
  if (!(time_scale > 0.0) || !std::isfinite(time_scale))
    throw InvalidInput("time scale must be > 0");
  if (!(horizon > 0.0) || !std::isfinite(horizon))
    throw InvalidInput("planning horizon must be > 0");
  std::vector<TubeSpec> out;
  for (std::size_t n = 0; n < obstacles.size(); ++n) {
    const MovingObstacle& o = obstacles[n];
    if (o.spaces.empty() || o.spaces.size() != std::max<std::size_t>(o.times.size(), 1))
      throw InvalidInput("moving obstacle: one space per time needed");
    if (o.spaces.size() == 1) {
      if (std::isfinite(o.until))
        throw InvalidInput("moving obstacle: a static obstacle (one space) cannot leave");
      for (const ConvexPolygon& part : o.spaces[0].parts())
        out.push_back(TubeSpec::fixed(part));
      continue;
    }
    for (std::size_t k = 0; k + 1 < o.times.size(); ++k) {
      if (!(o.times[k + 1] > o.times[k]))
        throw InvalidInput("moving obstacle: times must increase");
    }
    if (std::isfinite(o.until) && o.times.back() != o.until)
      throw InvalidInput(
          "moving obstacle: one that leaves has its last slice at its time of leaving");
    if (o.times.front() > 0.0 || o.times.back() < std::min(o.until, horizon))
      throw InvalidInput(
          "moving obstacle: its times must cover [0, horizon] (or [0, until] if it leaves)");
    for (std::size_t k = 0; k + 1 < o.times.size(); ++k) {
      for (const auto& [i, j] : matches[n][k])
        out.push_back(
            {o.spaces[k].parts()[i], o.spaces[k + 1].parts()[j], o.times[k], o.times[k + 1]});
    }
  }
  return out;
}

// Time buckets of the field's index: about one per slice interval of its finest obstacle.
std::size_t bucketCount(const std::vector<MovingObstacle>& obstacles, double horizon) {
  double finest = horizon;
  for (const MovingObstacle& o : obstacles) {
    for (std::size_t k = 0; k + 1 < o.times.size(); ++k)
      finest = std::min(finest, o.times[k + 1] - o.times[k]);
  }
  return static_cast<std::size_t>(std::clamp(std::ceil(horizon / finest), 1.0, 4096.0));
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
      tubes_(tubes(obstacles, matches_, radius, time_scale, horizon), horizon,
             bucketCount(obstacles, horizon)) {}

SpaceTimeField::~SpaceTimeField() = default;

std::size_t SpaceTimeField::memoryBytes() const {
  std::size_t bytes = sizeof(*this) + tubes_.memoryBytes() +
                      obstacles_.capacity() * sizeof(MovingObstacle) +
                      matches_.capacity() * sizeof(matches_[0]);
  for (std::size_t n = 0; n < obstacles_.size(); ++n) {
    const MovingObstacle& o = obstacles_[n];
    bytes += o.times.capacity() * sizeof(double) + o.spaces.capacity() * sizeof(ObstacleSpace);
    for (const ObstacleSpace& space : o.spaces) {
      bytes += space.size() * sizeof(ConvexPolygon);
      for (const ConvexPolygon& p : space.parts())  // vertices, one half-plane an edge
        bytes += p.size() * (sizeof(Point2) + 3 * sizeof(double));
    }
    for (const auto& m : matches_[n])
      bytes += sizeof(m) + m.capacity() * sizeof(m[0]);
  }
  return bytes;
}

bool SpaceTimeField::isFree(const Point2& p, double t) const {
  return !tubes_.hits(p, t, p, t, radius_);
}

bool SpaceTimeField::isSegmentFree(const Point2& a, double ta, const Point2& b, double tb,
                                   double margin) const {
  if (!(tb > ta))
    throw InvalidInput("space-time segment must go forward in time");
  if (!(margin >= 0.0))
    throw InvalidInput("space-time segment margin must be >= 0");
  return !tubes_.hits(a, ta, b, tb, radius_ + margin);
}

bool SpaceTimeField::isChainFree(const std::vector<Point2>& points,
                                 const std::vector<double>& times,
                                 const std::vector<double>& margins) const {
  for (std::size_t k = 0; k < margins.size(); ++k) {
    if (!(margins[k] >= 0.0))
      throw InvalidInput("space-time chain margins must be >= 0");
    if (k + 1 < times.size() && !(times[k + 1] > times[k]))
      throw InvalidInput("space-time chain must go forward in time");
  }
  return !tubes_.hitsChain(points, times, margins, radius_);
}

ObstacleSpace crossSectionAt(
    const MovingObstacle& o, double t,
    const std::vector<std::vector<std::pair<std::size_t, std::size_t>>>* matches) {
  if (o.spaces.size() == 1)
    return o.spaces[0];
  if (!o.presentAt(t))
    throw InvalidInput("moving obstacle: no cross-section after it left");
  const auto it = std::upper_bound(o.times.begin(), o.times.end(), t);
  const std::size_t k = std::clamp<std::size_t>(static_cast<std::size_t>(it - o.times.begin()), 1,
                                                o.times.size() - 1);
  const double f = (t - o.times[k - 1]) / (o.times[k] - o.times[k - 1]);
  const ObstacleSpace &a = o.spaces[k - 1], &b = o.spaces[k];
  std::vector<ConvexPolygon> parts;
  for (const auto& [i, j] : matches ? (*matches)[k - 1] : matchParts(a, b))
    parts.push_back(sliceCrossSection(a.parts()[i], b.parts()[j], f));
  return ObstacleSpace(std::move(parts));
}

std::vector<ObstacleSpace> SpaceTimeField::crossSections(double t) const {
  std::vector<ObstacleSpace> out;
  for (std::size_t n = 0; n < obstacles_.size(); ++n) {
    if (obstacles_[n].presentAt(t))
      out.push_back(crossSectionAt(obstacles_[n], t, &matches_[n]));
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

SpaceTimeExtent SpaceTimeStateSpace::extent() const {
  const auto& b = getBounds();
  return {b.low[0], b.high[0], b.low[1], b.high[1], b.high[2], speed_};
}

DubinsSpaceTime::DubinsSpaceTime(double x0, double x1, double y0, double y1, double horizon,
                                 double turn_radius, double speed, double time_weight)
    : turn_radius_(turn_radius), extent_{x0, x1, y0, y1, horizon, speed} {
  if (!(x1 > x0) || !(y1 > y0) || !(horizon > 0.0) || !(speed > 0.0) || !(time_weight > 0.0) ||
      !(turn_radius > 0.0))
    throw InvalidInput(
        "Dubins space-time needs x1 > x0, y1 > y0, horizon > 0, turn radius > 0, speed > 0 and "
        "time_weight > 0");
  setName("DubinsSpaceTime");
  auto plane = std::make_shared<DubinsSpace>(turn_radius);
  ompl::base::RealVectorBounds xy(2);
  xy.setLow(0, x0), xy.setHigh(0, x1);
  xy.setLow(1, y0), xy.setHigh(1, y1);
  plane->setBounds(xy);
  auto time = std::make_shared<ompl::base::RealVectorStateSpace>(1);
  time->setBounds(0.0, horizon);
  addSubspace(plane, 1.0);
  addSubspace(time, time_weight * speed);
  lock();
}

namespace {

namespace ob = ompl::base;

bool isTimeSpace(const ob::StateSpace& s) {
  if (dynamic_cast<const ob::TimeStateSpace*>(&s) != nullptr)
    return true;
  const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(&s);
  return rv != nullptr && rv->getDimension() == 1;
}

double* timeSlot(ob::State* s, bool vector) {
  return vector ? &s->as<ob::RealVectorStateSpace::StateType>()->values[0]
                : &s->as<ob::TimeStateSpace::StateType>()->position;
}

}  // namespace

SpaceTimeView::SpaceTimeView(const ompl::base::StateSpace& space)
    : plane_([&]() -> PlaneView {
        const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(&space);
        if (rv != nullptr && rv->getDimension() == 3)
          return PlaneView(space);
        const auto* c = dynamic_cast<const ob::CompoundStateSpace*>(&space);
        if (c == nullptr || c->getSubspaceCount() != 2 || !isTimeSpace(*c->getSubspace(1)))
          throw InvalidInput("state space '" + space.getName() +
                             "' is not a built-in space-time space (RealVector(3) x, y, t, or a "
                             "compound of a plane space and a time): pass a SpaceTimeView");
        return PlaneView(space);  // a compound: its first component's view
      }()) {
  if (dynamic_cast<const ob::CompoundStateSpace*>(&space) == nullptr) {
    time_ = [](const ob::State* s) {
      return s->as<ob::RealVectorStateSpace::StateType>()->values[2];
    };
    set_time_ = [](ob::State* s, double t) {
      s->as<ob::RealVectorStateSpace::StateType>()->values[2] = t;
    };
    place_ = [](ob::State* s, const Point2& p, double, double t) {
      double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
      v[0] = p.x(), v[1] = p.y(), v[2] = t;
    };
    return;
  }
  const auto* c = space.as<ob::CompoundStateSpace>();
  const bool vector = dynamic_cast<const ob::TimeStateSpace*>(c->getSubspace(1).get()) == nullptr;
  time_ = [vector](const ob::State* s) {
    return *timeSlot(const_cast<ob::State*>(s->as<ob::CompoundState>()->components[1]), vector);
  };
  set_time_ = [vector](ob::State* s, double t) {
    *timeSlot(s->as<ob::CompoundState>()->components[1], vector) = t;
  };
  const ob::StateSpace* plane = c->getSubspace(0).get();
  const bool se2 = dynamic_cast<const ob::SE2StateSpace*>(plane) != nullptr;
  const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(plane);
  if (!se2 && (rv == nullptr || rv->getDimension() != 2))
    return;  // a deeper plane component: no built-in place
  place_ = [se2, vector](ob::State* s, const Point2& p, double heading, double t) {
    ob::State* xy = s->as<ob::CompoundState>()->components[0];
    if (se2) {
      xy->as<ob::SE2StateSpace::StateType>()->setXY(p.x(), p.y());
      xy->as<ob::SE2StateSpace::StateType>()->setYaw(heading);
    } else {
      double* v = xy->as<ob::RealVectorStateSpace::StateType>()->values;
      v[0] = p.x(), v[1] = p.y();
    }
    *timeSlot(s->as<ob::CompoundState>()->components[1], vector) = t;
  };
}

SpaceTimeView::SpaceTimeView(PlaneView plane, TimeOf time, Place place)
    : plane_(std::move(plane)), time_(std::move(time)), place_(std::move(place)) {
  if (!time_)
    throw InvalidInput("SpaceTimeView needs a time");
}

void SpaceTimeView::place(ompl::base::State* s, const Point2& p, double heading, double t) const {
  if (!place_)
    throw InvalidInput("this SpaceTimeView cannot write states");
  place_(s, p, heading, t);
}

void SpaceTimeView::setTime(ompl::base::State* s, double t) const {
  if (set_time_) {
    set_time_(s, t);
    return;
  }
  throw InvalidInput("this SpaceTimeView cannot write states");
}

std::uint32_t SeedSequence::next() {
  std::uint64_t x = seed_.load() * 0x9e3779b97f4a7c15ULL + (count_++ + 1) * 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 31;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 29;
  // OMPL warns on a zero seed.
  return static_cast<std::uint32_t>(x) | 1u;
}

SpaceTimeSampler::SpaceTimeSampler(const ompl::base::StateSpace* space,
                                   const SpaceTimeExtent& extent, const Point2& start,
                                   const Point2& goal, std::uint32_t seed)
    : ompl::base::StateSampler(space),
      view_(*space),
      extent_(extent),
      start_(start),
      goal_(goal),
      heading_(dynamic_cast<const ompl::base::CompoundStateSpace*>(space) != nullptr) {
  rng_.setLocalSeed(seed);
}

double SpaceTimeSampler::heading() {
  return heading_ ? rng_.uniformReal(-std::numbers::pi, std::numbers::pi) : 0.0;
}

std::pair<double, double> SpaceTimeSampler::window(const Point2& p, double bound) const {
  return {(p - start_).norm() / extent_.speed,
          std::min(bound, extent_.horizon) - (goal_ - p).norm() / extent_.speed};
}

bool SpaceTimeSampler::sampleBounded(ompl::base::State* state, double bound) {
  for (int attempt = 0; attempt < 64; ++attempt) {
    const Point2 p(rng_.uniformReal(extent_.x0, extent_.x1),
                   rng_.uniformReal(extent_.y0, extent_.y1));
    const auto [earliest, latest] = window(p, bound);
    if (earliest <= latest) {
      const double h = heading();
      view_.place(state, p, h, rng_.uniformReal(earliest, latest));
      return true;
    }
  }
  return false;
}

void SpaceTimeSampler::sampleUniform(ompl::base::State* state) {
  if (sampleBounded(state, extent_.horizon))
    return;
  // No reachable window found: plain uniform.
  const Point2 p(rng_.uniformReal(extent_.x0, extent_.x1),
                 rng_.uniformReal(extent_.y0, extent_.y1));
  const double h = heading();
  view_.place(state, p, h, rng_.uniformReal(0.0, extent_.horizon));
}

void SpaceTimeSampler::sampleUniformNear(ompl::base::State* state, const ompl::base::State* near,
                                         double distance) {
  const Point2 c = view_.xy(near);
  const Point2 p(rng_.uniformReal(c.x() - distance, c.x() + distance),
                 rng_.uniformReal(c.y() - distance, c.y() + distance));
  const double h = heading();
  view_.place(state, p, h,
              rng_.uniformReal(view_.time(near) - distance / extent_.speed,
                               view_.time(near) + distance / extent_.speed));
  space_->enforceBounds(state);
}

void SpaceTimeSampler::sampleGaussian(ompl::base::State* state, const ompl::base::State* mean,
                                      double stdDev) {
  const Point2 c = view_.xy(mean);
  const Point2 p(rng_.gaussian(c.x(), stdDev), rng_.gaussian(c.y(), stdDev));
  const double h = heading();
  view_.place(state, p, h, rng_.gaussian(view_.time(mean), stdDev / extent_.speed));
  space_->enforceBounds(state);
}

SpaceTimeGoal::SpaceTimeGoal(const ompl::base::SpaceInformationPtr& si,
                             const SpaceTimeExtent& extent, const Point2& start, const Point2& goal,
                             double tolerance, std::shared_ptr<SeedSequence> seeds)
    : ompl::base::GoalSampleableRegion(si),
      start_(start),
      goal_(goal),
      view_(*si->getStateSpace()),
      extent_(extent),
      heading_(dynamic_cast<const ompl::base::CompoundStateSpace*>(si->getStateSpace().get()) !=
               nullptr),
      seeds_(std::move(seeds)) {
  setThreshold(tolerance);
  reseed();
}

void SpaceTimeGoal::reseed() {
  rng_.setLocalSeed(seeds_->next());
}

double SpaceTimeGoal::distanceGoal(const ompl::base::State* state) const {
  return (view_.xy(state) - goal_).norm();
}

void SpaceTimeGoal::sampleGoal(ompl::base::State* state) const {
  const double earliest = std::min((goal_ - start_).norm() / extent_.speed, extent_.horizon);
  const double t = rng_.uniformReal(earliest, extent_.horizon);
  view_.place(state, goal_, heading_ ? rng_.uniformReal(-std::numbers::pi, std::numbers::pi) : 0.0,
              t);
}

unsigned int SpaceTimeGoal::maxSampleCount() const {
  return std::numeric_limits<unsigned int>::max();
}

SpaceTimeValidityChecker::SpaceTimeValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<const SpaceTimeField> field)
    : SpaceTimeValidityChecker(si, std::move(field), SpaceTimeView(*si->getStateSpace())) {}

SpaceTimeValidityChecker::SpaceTimeValidityChecker(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<const SpaceTimeField> field,
                                                   SpaceTimeView view)
    : ompl::base::StateValidityChecker(si), FieldQueries(std::move(field)), view_(std::move(view)) {
  specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
}

bool SpaceTimeValidityChecker::isValid(const ompl::base::State* state) const {
  countCall();
  return guarded(false, [&] {
    return si_->satisfiesBounds(state) && field_->isFree(view_.xy(state), view_.time(state));
  });
}

double SpaceTimeValidityChecker::clearance(const ompl::base::State* state) const {
  return guarded(0.0, [&] { return field_->clearance(view_.xy(state), view_.time(state)); });
}

SpaceTimeMotionValidator::SpaceTimeMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<const SpaceTimeField> field,
                                                   double speed)
    : SpaceTimeMotionValidator(si, std::move(field), SpeedBounds{0.0, speed},
                               SpaceTimeView(*si->getStateSpace())) {}

SpaceTimeMotionValidator::SpaceTimeMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<const SpaceTimeField> field,
                                                   SpeedBounds speeds, SpaceTimeView view,
                                                   double max_deviation)
    : ompl::base::MotionValidator(si),
      FieldQueries(std::move(field)),
      speeds_(speeds),
      view_(std::move(view)),
      max_deviation_(max_deviation > 0.0 ? max_deviation : 0.1 * field_->radius()) {
  if (!(speeds.min >= 0.0) || !(speeds.max > speeds.min) || !std::isfinite(speeds.max))
    throw InvalidInput("space-time speed bounds need 0 <= min < max");
}

bool SpaceTimeMotionValidator::feasible(const ompl::base::State* s1,
                                        const ompl::base::State* s2) const {
  const double dt = view_.time(s2) - view_.time(s1);
  if (!(dt > 0.0))
    return false;
  const double d = view_.plane().length(s1, s2);
  return d <= speeds_.max * dt * (1.0 + 1e-9) && d >= speeds_.min * dt * (1.0 - 1e-9);
}

bool SpaceTimeMotionValidator::sweptFree(const ompl::base::State* s1, const ompl::base::State* s2,
                                         double f) const {
  const double ta = view_.time(s1), tb = view_.time(s2);
  if (view_.plane().straight()) {
    const Point2 pa = view_.xy(s1), pb = view_.xy(s2);
    return field_->isSegmentFree(pa, ta, pa + f * (pb - pa), ta + f * (tb - ta));
  }
  ompl::base::State* end = si_->allocState();
  si_->getStateSpace()->interpolate(s1, s2, f, end);
  bool free = true;
  try {
    CurvePieces c = cutCurve(*si_, view_.plane(), s1, end, max_deviation_);
    free = piecesInside(view_.plane(), c);
    const double te = ta + f * (tb - ta);
    for (double& t : c.fractions)  // fractions of the motion to times
      t = ta + t * (te - ta);
    free = free && field_->isChainFree(c.points, c.fractions, c.deviations);
  } catch (const InvalidInput&) {  // a curve the field cannot answer for: not free
    free = false;
  } catch (...) {
    si_->freeState(end);
    throw;  // to checkMotion's guard, which records it
  }
  si_->freeState(end);
  return free;
}

bool SpaceTimeMotionValidator::checkMotion(const ompl::base::State* s1,
                                           const ompl::base::State* s2) const {
  countCall();
  const bool ok = guarded(
      false, [&] { return feasible(s1, s2) && si_->isValid(s2) && sweptFree(s1, s2, 1.0); });
  countMotion(ok, valid_, invalid_);
  return ok;
}

bool SpaceTimeMotionValidator::checkMotion(
    const ompl::base::State* s1, const ompl::base::State* s2,
    std::pair<ompl::base::State*, double>& last_valid) const {
  if (checkMotion(s1, s2))
    return true;
  // Infeasible in time or speed: no part of the motion is usable.
  double lo = 0.0;
  if (feasible(s1, s2))
    lo = guarded(0.0, [&] {
      return detail::lastFreeFraction([&](double f) { return sweptFree(s1, s2, f); });
    });
  if (last_valid.first)
    si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
  last_valid.second = lo;
  return false;
}

}  // namespace obspace::collision
