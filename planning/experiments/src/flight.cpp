#include <obspace/experiments/flight.hpp>
#include <obspace/scenarios/certify.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <box2d/box2d.h>

namespace obspace::planning {
namespace {

// Reference position and velocity of a timed path at time t (held at the end).
std::pair<Point2, Point2> reference(const std::vector<Waypoint>& plan, double t) {
  if (t <= plan.front().t)
    return {plan.front().p, Point2::Zero()};
  if (t >= plan.back().t)
    return {plan.back().p, Point2::Zero()};
  const auto it = std::upper_bound(plan.begin(), plan.end(), t,
                                   [](double v, const Waypoint& w) { return v < w.t; });
  const Waypoint& b = *it;
  const Waypoint& a = *(it - 1);
  const double span = b.t - a.t;
  const double f = span > 0.0 ? (t - a.t) / span : 1.0;
  return {a.p + f * (b.p - a.p), span > 0.0 ? Point2((b.p - a.p) / span) : Point2::Zero()};
}

// Counts begin-contacts of the ego's sensor fixture.
class Touches final : public b2ContactListener {
 public:
  void BeginContact(b2Contact*) override { ++count; }
  int count = 0;
};

}  // namespace

Point2 ObstacleTrack::at(double t) const {
  if (positions.size() == 1 || t <= 0.0)
    return positions.front();
  const double u = t / dt;
  const std::size_t k = static_cast<std::size_t>(u);
  if (k + 1 >= positions.size())
    return positions.back();
  const double f = u - static_cast<double>(k);
  return (1.0 - f) * positions[k] + f * positions[k + 1];
}

std::vector<Waypoint> timeAtSpeed(const std::vector<Point2>& path, double speed) {
  if (path.empty() || !(speed > 0.0))
    throw InvalidInput("timed path needs points and a speed > 0");
  std::vector<Waypoint> out{{path.front(), 0.0}};
  for (std::size_t k = 1; k < path.size(); ++k)
    out.push_back({path[k], out.back().t + (path[k] - path[k - 1]).norm() / speed});
  return out;
}

FlightResult flyEpisode(const std::vector<Waypoint>& plan, const std::vector<ObstacleTrack>& tracks,
                        const FlightConfig& c) {
  if (plan.empty())
    throw InvalidInput("flight: empty plan");
  // Box2D works best with bodies of about one unit: one unit is one separation radius, and the
  // step keeps every body's motion per step well under Box2D's 2-unit translation cap.
  const double unit = c.separation;
  auto toB2 = [&](const Point2& p) {
    return b2Vec2(static_cast<float>(p.x() / unit), static_cast<float>(p.y() / unit));
  };
  // Box2D stores float positions: work relative to the start so large world coordinates keep
  // their precision.
  const Point2 origin = plan.front().p;
  b2World world(b2Vec2(0.0f, 0.0f));
  Touches touches;
  world.SetContactListener(&touches);

  b2BodyDef ego_def;
  ego_def.type = b2_dynamicBody;
  ego_def.allowSleep = false;
  ego_def.position = toB2(Point2::Zero());
  b2Body* ego = world.CreateBody(&ego_def);
  b2CircleShape ego_shape;
  ego_shape.m_radius = 1.0f;  // the separation radius
  b2FixtureDef ego_fixture;
  ego_fixture.shape = &ego_shape;
  ego_fixture.isSensor = true;
  ego_fixture.density = 1.0f;
  ego->CreateFixture(&ego_fixture);

  std::vector<b2Body*> bodies;
  for (const ObstacleTrack& track : tracks) {
    if (track.positions.empty())
      throw InvalidInput("flight: obstacle track without positions");
    b2BodyDef def;
    def.type = b2_kinematicBody;
    def.allowSleep = false;
    def.position = toB2(track.at(0.0) - origin);
    b2Body* body = world.CreateBody(&def);
    b2CircleShape point;
    point.m_radius = 1e-3f;  // the obstacle's true position, as a tiny disc
    body->CreateFixture(&point, 0.0f);
    bodies.push_back(body);
  }

  const double kp = c.bandwidth * c.bandwidth, kd = 2.0 * c.bandwidth;
  const double end = plan.back().t + c.settle;
  FlightResult r;
  r.min_distance = std::numeric_limits<double>::infinity();
  const float mass = ego->GetMass();
  double t = 0.0;
  for (;;) {
    const Point2 p = Point2(ego->GetPosition().x, ego->GetPosition().y) * unit + origin;
    const Point2 v = Point2(ego->GetLinearVelocity().x, ego->GetLinearVelocity().y) * unit;
    const auto [ref, ref_v] = reference(plan, t);
    r.max_tracking_error = std::max(r.max_tracking_error, (ref - p).norm());
    for (const ObstacleTrack& track : tracks)
      r.min_distance = std::min(r.min_distance, (track.at(t) - p).norm());
    if (touches.count > 0)
      r.loss = true;
    if ((t >= plan.back().t && (p - plan.back().p).norm() <= c.goal_tolerance) || t >= end) {
      r.reached = (p - plan.back().p).norm() <= c.goal_tolerance;
      break;
    }
    // PD tracking with the commanded acceleration clipped to the limit.
    Point2 a = kp * (ref - p) + kd * (ref_v - v);
    if (a.norm() > c.acceleration)
      a *= c.acceleration / a.norm();
    ego->ApplyForceToCenter(toB2(mass * a), true);
    for (std::size_t k = 0; k < tracks.size(); ++k) {
      const Point2 next = tracks[k].at(t + c.step);
      const Point2 now =
          Point2(bodies[k]->GetPosition().x, bodies[k]->GetPosition().y) * unit + origin;
      bodies[k]->SetLinearVelocity(toB2((next - now) / c.step));
    }
    world.Step(static_cast<float>(c.step), 8, 3);
    t += c.step;
  }
  r.duration = t;
  return r;
}

double wilsonUpper95(std::uint64_t k, std::uint64_t n) {
  return scenarios::wilson95(k, n).hi;
}

}  // namespace obspace::planning
