#include <obspace/collision/detail/box_grid.hpp>
#include <obspace/experiments/flight.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/scenarios/certify.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <box2d/box2d.h>

namespace obspace::experiments {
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

// The obstacles of one flight in the Box2D world, each a kinematic body steered onto its true
// track every step. A body exists only while it is within `activation` units of the ego (kept
// until twice as far): elsewhere its centre is integrated by the float operations of Box2D's
// island solver for a lone kinematic body (b2Island::Solve: translation clamped to
// b2_maxTranslation, c += h v), so a body created later sits exactly where it would have been
// and every contact, touch and position is the one of a world holding every body all along.
// Why safe: each body moves at most b2_maxTranslation (2 units) a step, so an obstacle at more
// than `activation` units needs more than (activation - 1) / 4 steps to touch the ego's 1-unit
// disc; a body created before that has its broad-phase pair in time (a pair is found the step
// its fixture is created and whenever boxes come to overlap).
//
// A standing obstacle's centre reaches a fixed point within a step or two (the steering velocity
// only undoes the float rounding of its position); from then on it is frozen: neither steered nor
// integrated (its body, if any, keeps the velocity that leaves it in place), and found near the
// ego through a grid of the standing positions. The nearest distance to the standing obstacles
// comes from the same grid. So a step costs the moving obstacles and those near the ego.
//
// An obstacle that leaves (ObstacleTrack::until) is retired once the flight's time passes it:
// its body, if any, is destroyed and it is neither steered nor measured again.
class FlightObstacles {
 public:
  FlightObstacles(b2World& world, const std::vector<ObstacleTrack>& tracks, const Point2& origin,
                  double unit, double activation)
      : world_(world), tracks_(tracks), origin_(origin), unit_(unit), activation_(activation) {
    std::vector<detail::BoxGrid::Item> standing;  // points: zero-size boxes over all time
    for (std::size_t k = 0; k < tracks.size(); ++k) {
      const ObstacleTrack& track = tracks[k];
      if (track.positions.empty())
        throw InvalidInput("flight: obstacle track without positions");
      if (!(track.dt > 0.0) || !std::isfinite(track.dt))
        throw InvalidInput("flight: obstacle track with a time step that is not positive");
      if (!(track.until >= 0.0) || (track.leaves() && track.positions.size() < 2))
        throw InvalidInput("flight: an obstacle track that leaves must move and leave at >= 0 s");
      centres_.push_back(toB2(track.at(0.0)));
      loose_.push_back(k);
      if (track.positions.size() == 1) {
        const Point2& q = track.positions.front();
        standing.push_back({{q.x(), q.y(), q.x(), q.y()}});
        standing.back().id = static_cast<std::uint32_t>(k);
      } else {
        moving_.push_back(k);
      }
    }
    standing_ = detail::BoxGrid(standing);
    next_leaving_ = nextLeaving();
    bodies_.assign(tracks.size(), nullptr);
    velocities_.assign(tracks.size(), b2Vec2(0.0f, 0.0f));
    frozen_.assign(tracks.size(), false);
    if (activation_ <= 0.0) {
      for (std::size_t k = 0; k < tracks.size(); ++k)
        create(k);
    }
  }

  /// [m] The least distance from p to an obstacle's true position at time t.
  double nearest(double t, const Point2& p) const {
    double best = standing_.nearest(
        p.x(), p.y(), [&](std::uint32_t k) { return (tracks_[k].positions.front() - p).norm(); });
    for (const std::size_t k : moving_)
      best = std::min(best, (tracks_[k].at(t) - p).norm());
    return best;
  }

  /// Retires the moving obstacles that left before time t (ObstacleTrack::until < t); a step
  /// before the next leaving costs one comparison.
  void retire(double t) {
    if (!(next_leaving_ < t))
      return;
    const auto gone = [&](std::size_t k) { return tracks_[k].until < t; };
    for (const std::size_t k : moving_) {
      if (gone(k) && bodies_[k] != nullptr) {
        world_.DestroyBody(bodies_[k]);
        bodies_[k] = nullptr;
      }
    }
    std::erase_if(active_, [&](std::size_t k) { return bodies_[k] == nullptr; });
    std::erase_if(loose_, gone);
    std::erase_if(moving_, gone);
    next_leaving_ = nextLeaving();
  }

  /// Every obstacle's true position in the Box2D world (world frame [m]).
  std::vector<Point2> positions() const {
    std::vector<Point2> out;
    out.reserve(centres_.size());
    for (const b2Vec2& c : centres_)
      out.emplace_back(Point2(c.x, c.y) * unit_ + origin_);
    return out;
  }

  /// Creates the bodies within activation range of the ego's centre (Box2D units) and removes
  /// those beyond twice that.
  void activate(const b2Vec2& ego) {
    if (activation_ <= 0.0)
      return;
    const double near = activation_ * activation_, far = 4.0 * near;
    auto d2 = [&](std::size_t k) {
      const b2Vec2 d = centres_[k] - ego;
      return static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y;
    };
    std::vector<std::size_t> fresh;
    for (const std::size_t k : loose_) {
      if (bodies_[k] == nullptr && d2(k) < near)
        fresh.push_back(k);
    }
    // Frozen standing obstacles near the ego: their true positions lie within a thousandth of a
    // unit of their centres, so a reach of one unit more finds every centre within range.
    const Point2 at = Point2(ego.x, ego.y) * unit_ + origin_;
    const double reach = (activation_ + 1.0) * unit_;
    standing_.any({at.x() - reach, at.y() - reach, at.x() + reach, at.y() + reach},
                  [&](std::uint32_t k) {
                    if (frozen_[k] && bodies_[k] == nullptr && d2(k) < near)
                      fresh.push_back(k);
                    return false;
                  });
    for (std::size_t n = 0; n < active_.size();) {
      const std::size_t k = active_[n];
      if (d2(k) > far) {
        world_.DestroyBody(bodies_[k]);
        bodies_[k] = nullptr;
        active_[n] = active_.back();
        active_.pop_back();
      } else {
        ++n;
      }
    }
    std::sort(fresh.begin(), fresh.end());  // created in obstacle order, as a full scan would
    for (const std::size_t k : fresh)
      create(k);
  }

  /// Sets each unfrozen body's velocity to reach its track's position at time `next` in one step.
  void steer(double next, double step) {
    for (const std::size_t k : loose_) {
      const Point2 now = Point2(centres_[k].x, centres_[k].y) * unit_ + origin_;
      const Point2 v = (tracks_[k].at(next) - now) / step;
      velocities_[k] = b2Vec2(static_cast<float>(v.x() / unit_), static_cast<float>(v.y() / unit_));
      if (bodies_[k] != nullptr)
        bodies_[k]->SetLinearVelocity(velocities_[k]);
    }
  }

  /// After world.Step(h): the unfrozen centres, read from the bodies or integrated as Box2D
  /// would; a standing obstacle whose centre did not move is frozen.
  void advance(float h) {
    for (std::size_t n = 0; n < loose_.size();) {
      const std::size_t k = loose_[n];
      const b2Vec2 before = centres_[k];
      if (bodies_[k] != nullptr) {
        centres_[k] = bodies_[k]->GetPosition();
      } else {
        b2Vec2 v = velocities_[k];
        const b2Vec2 translation = h * v;
        if (b2Dot(translation, translation) > b2_maxTranslationSquared)
          v *= b2_maxTranslation / translation.Length();
        centres_[k] += h * v;
      }
      if (tracks_[k].positions.size() == 1 && centres_[k].x == before.x &&
          centres_[k].y == before.y) {
        frozen_[k] = true;  // the same velocity again leaves it here: a fixed point
        loose_[n] = loose_.back();
        loose_.pop_back();
      } else {
        ++n;
      }
    }
  }

 private:
  /// A world position in Box2D's frame (relative to the origin, in units).
  b2Vec2 toB2(const Point2& p) const {
    return b2Vec2(static_cast<float>((p.x() - origin_.x()) / unit_),
                  static_cast<float>((p.y() - origin_.y()) / unit_));
  }
  /// The earliest time a moving obstacle still in the flight leaves (infinite: none leaves).
  double nextLeaving() const {
    double t = std::numeric_limits<double>::infinity();
    for (const std::size_t k : moving_)
      t = std::min(t, tracks_[k].until);
    return t;
  }
  void create(std::size_t k) {
    b2BodyDef def;
    def.type = b2_kinematicBody;
    def.allowSleep = false;
    def.position = centres_[k];
    def.linearVelocity = velocities_[k];
    b2Body* body = world_.CreateBody(&def);
    b2CircleShape point;
    point.m_radius = 1e-3f;  // the obstacle's true position, as a tiny disc
    body->CreateFixture(&point, 0.0f);
    bodies_[k] = body;
    active_.push_back(k);
  }

  b2World& world_;
  const std::vector<ObstacleTrack>& tracks_;
  Point2 origin_;
  double unit_, activation_;
  std::vector<b2Vec2> centres_, velocities_;
  std::vector<b2Body*> bodies_;
  std::vector<bool> frozen_;
  std::vector<std::size_t> loose_;   // not frozen: steered and integrated every step
  std::vector<std::size_t> moving_;  // tracks of more than one position
  std::vector<std::size_t> active_;  // with a body
  detail::BoxGrid standing_;         // tracks of one position
  double next_leaving_ = 0.0;        // nextLeaving(), kept up to date by retire
};

}  // namespace

Point2 planPosition(const std::vector<Waypoint>& plan, double t) {
  if (plan.empty())
    throw InvalidInput("planPosition: empty plan");
  return reference(plan, t).first;
}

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

std::vector<Waypoint> timeRestToRest(const std::vector<Point2>& path, double speed, double accel,
                                     double dt) {
  if (path.empty() || !(speed > 0.0) || !(accel > 0.0) || !(dt > 0.0))
    throw InvalidInput("rest-to-rest timing needs points, speed, acceleration and step > 0");
  std::vector<Waypoint> out{{path.front(), 0.0}};
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Point2 a = path[k - 1], d = path[k] - a;
    const double length = d.norm();
    if (length <= 0.0)
      continue;
    // Accelerate to the peak speed, cruise, brake: the peak is below `speed` on short segments.
    const double peak = std::min(speed, std::sqrt(accel * length));
    const double ramp = peak / accel, cruise = (length - peak * ramp) / peak;
    const double total = 2.0 * ramp + cruise;
    auto along = [&](double t) {
      if (t < ramp)
        return 0.5 * accel * t * t;
      if (t < ramp + cruise)
        return 0.5 * peak * ramp + peak * (t - ramp);
      const double left = total - t;
      return length - 0.5 * accel * left * left;
    };
    const double t0 = out.back().t;
    const int n = std::max(1, static_cast<int>(std::ceil(total / dt)));
    for (int i = 1; i <= n; ++i) {
      const double t = total * i / n;
      out.push_back({a + (i == n ? 1.0 : along(t) / length) * d, t0 + t});
    }
  }
  return out;
}

std::optional<std::vector<Waypoint>> blendCorners(const std::vector<Waypoint>& plan, double accel,
                                                  double dt) {
  if (plan.size() < 2 || !(accel > 0.0) || !(dt > 0.0))
    throw InvalidInput("corner blending needs two waypoints, acceleration and step > 0");
  const std::size_t n = plan.size();
  std::vector<Point2> v(n - 1);  // velocity of each segment
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double span = plan[k + 1].t - plan[k].t;
    if (!(span > 0.0))
      return std::nullopt;
    v[k] = (plan[k + 1].p - plan[k].p) / span;
  }
  std::vector<double> blend(n, 0.0);  // blend duration at each interior waypoint
  for (std::size_t k = 1; k + 1 < n; ++k) {
    blend[k] = (v[k] - v[k - 1]).norm() / accel;
    if (blend[k] > plan[k].t - plan[k - 1].t || blend[k] > plan[k + 1].t - plan[k].t)
      return std::nullopt;
  }
  // Position at time t: on segment k away from blends, else inside the blend of waypoint k.
  auto at = [&](double t) {
    std::size_t k = static_cast<std::size_t>(
        std::upper_bound(plan.begin(), plan.end(), t,
                         [](double x, const Waypoint& w) { return x < w.t; }) -
        plan.begin());
    k = std::clamp<std::size_t>(k, 1, n - 1);  // t in [plan[k - 1].t, plan[k].t]
    for (std::size_t c : {k - 1, k}) {
      if (c == 0 || c + 1 >= n || std::abs(t - plan[c].t) > 0.5 * blend[c])
        continue;
      const double tau = t - (plan[c].t - 0.5 * blend[c]);
      const Point2 a = (v[c] - v[c - 1]) / blend[c];
      return Point2(plan[c].p - 0.5 * blend[c] * v[c - 1] + tau * v[c - 1] + 0.5 * tau * tau * a);
    }
    return Point2(plan[k - 1].p + (t - plan[k - 1].t) * v[k - 1]);
  };
  std::vector<Waypoint> out;
  const double t0 = plan.front().t, t1 = plan.back().t;
  const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / dt)));
  for (int i = 0; i <= steps; ++i) {
    const double t = i == steps ? t1 : t0 + (t1 - t0) * i / steps;
    out.push_back({i == steps ? plan.back().p : at(t), t});
  }
  return out;
}

std::vector<Waypoint> withoutSteadyWaypoints(const std::vector<Waypoint>& plan) {
  if (plan.size() < 3)
    return plan;
  auto velocity = [](const Waypoint& a, const Waypoint& b) {
    return Point2((b.p - a.p) / (b.t - a.t));
  };
  std::vector<Waypoint> out{plan.front()};
  for (std::size_t k = 1; k + 1 < plan.size(); ++k) {
    if (!(plan[k].t > out.back().t) || !(plan[k + 1].t > plan[k].t)) {
      out.push_back(plan[k]);  // not a timed motion: blendCorners refuses it
      continue;
    }
    const Point2 in = velocity(out.back(), plan[k]), on = velocity(plan[k], plan[k + 1]);
    if (!goesOnSteadily(in, on))
      out.push_back(plan[k]);
  }
  out.push_back(plan.back());
  return out;
}

namespace {

// Box2D works best with bodies of about one unit: one unit is one separation radius, and the
// step keeps every body's motion per step well under Box2D's 2-unit translation cap. Box2D
// stores float positions: the flight works relative to its start so large world coordinates
// keep their precision.
struct FlightFrame {
  double unit;
  Point2 origin;
  b2Vec2 toB2(const Point2& p) const {
    return b2Vec2(static_cast<float>(p.x() / unit), static_cast<float>(p.y() / unit));
  }
  Point2 position(const b2Body& b) const {
    return Point2(b.GetPosition().x, b.GetPosition().y) * unit + origin;
  }
  Point2 velocity(const b2Body& b) const {
    return Point2(b.GetLinearVelocity().x, b.GetLinearVelocity().y) * unit;
  }
};

// The ego: a sensor disc of the separation radius at the start, flying along the plan's first
// motion.
b2Body* createEgo(b2World& world, const FlightFrame& f, const std::vector<Waypoint>& first,
                  const FlightConfig& c) {
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.allowSleep = false;
  def.position = f.toB2(Point2::Zero());
  def.linearVelocity = f.toB2(reference(first, 0.5 * c.step).second);
  b2Body* ego = world.CreateBody(&def);
  b2CircleShape shape;
  shape.m_radius = 1.0f;  // the separation radius
  b2FixtureDef fixture;
  fixture.shape = &shape;
  fixture.isSensor = true;
  fixture.density = 1.0f;
  ego->CreateFixture(&fixture);
  return ego;
}

// The plan in force: the first one until a hook replaces it at one of its ticks.
class PlanInForce {
 public:
  PlanInForce(const std::vector<Waypoint>& first, const FlightHook* hook)
      : in_force_(&first), hook_(hook) {}
  const std::vector<Waypoint>& plan() const { return *in_force_; }
  void tick(double t, const Point2& p, const Point2& v, const FlightObstacles& obstacles) {
    if (!hook_ || t < next_tick_ - 1e-9)
      return;
    if (std::optional<std::vector<Waypoint>> next = hook_->tick(t, p, v, obstacles.positions())) {
      if (next->empty())
        throw InvalidInput("flight: a hook returned an empty plan");
      replaced_ = std::move(*next);
      in_force_ = &replaced_;
    }
    next_tick_ += hook_->period;
  }

 private:
  std::vector<Waypoint> replaced_;
  const std::vector<Waypoint>* in_force_;
  const FlightHook* hook_;
  double next_tick_ = 0.0;
};

// Fixed-wing state and L1 guidance to the virtual target: lateral acceleration
// 2 v^2 sin(eta) / L1 toward it, speed chosen to reach it in `lookahead` seconds.
struct FixedWing {
  double heading = 0.0, speed = 0.0;

  FixedWing(const std::vector<Waypoint>& first, const FlightConfig& c) {
    const auto [p0, v0] = reference(first, 0.5 * c.step);
    heading = std::atan2(v0.y(), v0.x());
    speed = std::clamp(v0.norm(), c.min_speed, c.max_speed);
  }

  void steer(b2Body& ego, const FlightFrame& f, const std::vector<Waypoint>& plan, double t,
             const Point2& p, const FlightConfig& c) {
    const Point2 to = reference(plan, t + c.lookahead).first - p;
    const double l1 = to.norm();
    double turn = 0.0, wanted = c.min_speed;
    if (l1 > 1e-9) {
      const double eta =
          std::remainder(std::atan2(to.y(), to.x()) - heading, 2.0 * std::numbers::pi);
      turn = 2.0 * speed * std::sin(eta) / l1;
      wanted = l1 / c.lookahead;
      if (std::cos(eta) < 0.0)  // target behind: turn hard toward it, slowly
        turn = std::copysign(c.max_turn_rate, eta), wanted = c.min_speed;
    }
    turn = std::clamp(turn, -c.max_turn_rate, c.max_turn_rate);
    wanted = std::clamp(wanted, c.min_speed, c.max_speed);
    speed += std::clamp(wanted - speed, -c.acceleration * c.step, c.acceleration * c.step);
    heading += turn * c.step;
    ego.SetLinearVelocity(f.toB2(speed * Point2(std::cos(heading), std::sin(heading))));
    ego.SetAngularVelocity(static_cast<float>(turn));
  }
};

// Velocity tracking: the velocity that reaches the reference's next position in one step (what
// Box2D's semi-implicit step flies exactly) plus position feedback, within the acceleration limit.
void steerHolonomic(b2Body& ego, const FlightFrame& f, const std::vector<Waypoint>& plan, double t,
                    const Point2& p, const Point2& ref, const FlightConfig& c) {
  const Point2 v = f.velocity(ego);
  const Point2 next = reference(plan, t + c.step).first;
  const Point2 wanted = (next - ref) / c.step + c.bandwidth * (ref - p);
  Point2 a = (wanted - v) / c.step;
  if (a.norm() > c.acceleration)
    a *= c.acceleration / a.norm();
  ego.ApplyForceToCenter(f.toB2(ego.GetMass() * a), true);
}

}  // namespace

FlightResult flyEpisode(const std::vector<Waypoint>& first,
                        const std::vector<ObstacleTrack>& tracks, const FlightConfig& c,
                        std::vector<Waypoint>* track, const FlightHook* hook) {
  if (first.empty())
    throw InvalidInput("flight: empty plan");
  if (hook && !(hook->period > 0.0))
    throw InvalidInput("flight: a hook's period must be > 0 s");
  const FlightFrame f{c.separation, first.front().p};
  b2World world(b2Vec2(0.0f, 0.0f));
  Touches touches;
  world.SetContactListener(&touches);
  b2Body* ego = createEgo(world, f, first, c);
  FlightObstacles obstacles(world, tracks, f.origin, f.unit, c.activation);
  PlanInForce in_force(first, hook);
  std::optional<FixedWing> wing;
  if (c.fixed_wing)
    wing.emplace(first, c);
  FlightResult r;
  r.min_distance = std::numeric_limits<double>::infinity();
  double t = 0.0;
  Point2 last = first.front().p;
  for (;;) {
    const Point2 p = f.position(*ego);
    in_force.tick(t, p, f.velocity(*ego), obstacles);
    const std::vector<Waypoint>& plan = in_force.plan();
    r.length += (p - last).norm();
    last = p;
    if (track)
      track->push_back({p, t});
    const auto [ref, ref_v] = reference(plan, t);
    if (t <= plan.back().t)
      r.max_tracking_error = std::max(r.max_tracking_error, (ref - p).norm());
    obstacles.retire(t);
    r.min_distance = std::min(r.min_distance, obstacles.nearest(t, p));
    obstacles.activate(ego->GetPosition());
    if (touches.count > 0)
      r.loss = true;
    const double to_goal = (p - plan.back().p).norm();
    if ((t >= plan.back().t && to_goal <= c.goal_tolerance) || t >= plan.back().t + c.settle) {
      r.reached = to_goal <= c.goal_tolerance;
      break;
    }
    if (wing)
      wing->steer(*ego, f, plan, t, p, c);
    else
      steerHolonomic(*ego, f, plan, t, p, ref, c);
    obstacles.steer(t + c.step, c.step);
    world.Step(static_cast<float>(c.step), 8, 3);
    obstacles.advance(static_cast<float>(c.step));
    t += c.step;
  }
  r.duration = t;
  return r;
}

double wilsonUpper95(std::uint64_t k, std::uint64_t n) {
  return scenarios::wilson95(k, n).hi;
}

}  // namespace obspace::experiments
