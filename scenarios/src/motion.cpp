// motion family: an aircraft-like obstacle flying a planned path (straight leg, then a turn) as a
// Dubins vehicle in Box2D, with truncated-Gaussian speed, heading and turn rate and a random wind.

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <box2d/box2d.h>
#include <nlohmann/json.hpp>

#include <obspace/obstacle_space/error.hpp>

#include "families.hpp"
#include "random.hpp"

namespace obspace::scenarios::detail {
namespace {

// Box2D is tuned for objects of 0.1-10 units and clamps motion to 2 units per step; flights move
// 25-35 m per 0.5 s step, so the simulation runs in units of 25 m (up to 100 m/s per step of 0.5
// s).
constexpr double kMetresPerUnit = 25.0;
constexpr double kStep = 0.5;          // s
constexpr double kMaxTurnRate = 0.12;  // rad/s, the Dubins bound (about 2.3 standard-rate turns)
constexpr int kChunk = 20000;          // flights per Box2D world

struct MotionParams {
  double heading;       // rad, planned initial heading
  double speed;         // m/s, nominal
  double speed_sd;      // m/s
  double heading_sd;    // rad
  double straight;      // s, duration of the straight leg
  double turn_rate;     // rad/s, signed, of the planned turn
  double horizon;       // s, prediction time
  double wind_sd;       // m/s per axis
  double turn_rate_sd;  // relative sd of each flight's turn rate (a share of turn_rate)
};

class MotionInstance final : public Instance {
 public:
  explicit MotionInstance(const MotionParams& p) : p_(p) {}

  /// Heading of the plan at time t for a flight turning at `rate` [rad/s].
  double plannedHeading(double t, double rate) const {
    return p_.heading + rate * std::max(0.0, t - p_.straight);
  }

  PointMatrix sample(Eigen::Index n, Rng& rng) const override {
    return sampleAt(p_.horizon, n, rng);
  }

  bool moving() const override { return true; }

  PointMatrix sampleAt(double t, Eigen::Index n, Rng& rng) const override {
    if (!(t > 0.0) || !std::isfinite(t))
      throw InvalidInput("motion: the prediction time must be > 0 s (got " + std::to_string(t) +
                         ")");
    PointMatrix out(n, 2);
    const int steps = static_cast<int>(std::ceil(t / kStep - 1e-9));
    for (Eigen::Index start = 0; start < n; start += kChunk) {
      const int count = static_cast<int>(std::min<Eigen::Index>(kChunk, n - start));
      flyChunk(count, rng, steps, t / steps, [&](int k, int i, const b2Vec2& p) {
        if (k == steps) {
          out(start + i, 0) = p.x * kMetresPerUnit;
          out(start + i, 1) = p.y * kMetresPerUnit;
        }
      });
    }
    return out;
  }

  std::vector<PointMatrix> realise(const std::vector<double>& times, Eigen::Index n,
                                   Rng& rng) const override {
    std::vector<PointMatrix> out(times.size(), PointMatrix(n, 2));
    if (times.empty())
      return out;
    const double end = std::max(times.back(), kStep);
    const int steps = static_cast<int>(std::ceil(end / kStep - 1e-9));
    const double dt = end / steps;
    // Every flight's positions at each step, then linear interpolation to the requested times.
    std::vector<Point2> track(static_cast<std::size_t>(steps + 1));
    for (Eigen::Index start = 0; start < n; start += kChunk) {
      const int count = static_cast<int>(std::min<Eigen::Index>(kChunk, n - start));
      std::vector<std::vector<Point2>> tracks(static_cast<std::size_t>(count), track);
      flyChunk(count, rng, steps, dt, [&](int k, int i, const b2Vec2& p) {
        tracks[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] =
            Point2(p.x, p.y) * kMetresPerUnit;
      });
      for (std::size_t j = 0; j < times.size(); ++j) {
        const double u = std::clamp(times[j] / dt, 0.0, static_cast<double>(steps));
        const int k = std::min(static_cast<int>(u), steps - 1);
        const double f = u - k;
        for (int i = 0; i < count; ++i) {
          const auto& tr = tracks[static_cast<std::size_t>(i)];
          out[j].row(start + i) = ((1.0 - f) * tr[static_cast<std::size_t>(k)] +
                                   f * tr[static_cast<std::size_t>(k + 1)])
                                      .transpose();
        }
      }
    }
    return out;
  }

  std::string describe() const override {
    return nlohmann::json{{"family", "motion"},
                          {"heading_rad", p_.heading},
                          {"speed_mps", p_.speed},
                          {"speed_sd_mps", p_.speed_sd},
                          {"heading_sd_rad", p_.heading_sd},
                          {"straight_s", p_.straight},
                          {"turn_rate_radps", p_.turn_rate},
                          {"horizon_s", p_.horizon},
                          {"wind_sd_mps", p_.wind_sd},
                          {"turn_rate_rel_sd", p_.turn_rate_sd}}
        .dump();
  }

  Sketch sketch() const override {
    Sketch s;
    std::vector<Point2> path{Point2::Zero()};
    Point2 p = Point2::Zero();
    const int steps = static_cast<int>(std::ceil(p_.horizon / kStep));
    for (int k = 0; k < steps; ++k) {
      const double psi = plannedHeading((k + 0.5) * kStep, p_.turn_rate);
      p += p_.speed * kStep * Point2(std::cos(psi), std::sin(psi));
      path.push_back(p);
    }
    s.paths.push_back(std::move(path));
    s.markers.push_back(Point2::Zero());
    return s;
  }

 private:
  // Flies `count` flights at once in one zero-gravity world for `steps` steps of dt seconds and
  // reports each flight's position (in world units) after step k as record(k, flight, position);
  // k = 0 is the start.
  template <typename Record>
  void flyChunk(int count, Rng& rng, int steps, double dt, Record&& record) const {
    b2World world(b2Vec2(0.0f, 0.0f));
    struct Flight {
      b2Body* body;
      double speed, heading_offset, turn_rate;
      b2Vec2 wind;  // units/s
    };
    std::vector<Flight> flights;
    flights.reserve(static_cast<std::size_t>(count));
    std::normal_distribution<double> gust(0.0, p_.wind_sd);
    for (int i = 0; i < count; ++i) {
      Flight f;
      f.speed = truncatedNormal(rng, p_.speed, p_.speed_sd);
      f.heading_offset = truncatedNormal(rng, 0.0, p_.heading_sd);
      f.turn_rate = p_.turn_rate * truncatedNormal(rng, 1.0, p_.turn_rate_sd);
      const double wx = gust(rng), wy = gust(rng);
      f.wind =
          b2Vec2(static_cast<float>(wx / kMetresPerUnit), static_cast<float>(wy / kMetresPerUnit));
      // No fixtures: collisions between flights are off by construction, and the broad-phase has
      // nothing to pair (every flight starts at the same point, so filtered fixtures would still
      // make it test all pairs). Box2D gives a fixture-less dynamic body unit mass.
      b2BodyDef def;
      def.type = b2_dynamicBody;
      def.allowSleep = false;
      def.angle = static_cast<float>(p_.heading + f.heading_offset);
      f.body = world.CreateBody(&def);
      flights.push_back(f);
    }
    for (int i = 0; i < count; ++i)
      record(0, i, flights[static_cast<std::size_t>(i)].body->GetPosition());
    for (int k = 0; k < steps; ++k) {
      const double t = k * dt;
      for (Flight& f : flights) {
        // Dubins steering: turn toward the commanded heading at a bounded rate, fly at constant
        // airspeed along the body heading, drift with the wind.
        const double angle = f.body->GetAngle();
        const double error =
            wrapAngle(plannedHeading(t + dt, f.turn_rate) + f.heading_offset - angle);
        const double rate = std::clamp(error / dt, -kMaxTurnRate, kMaxTurnRate);
        f.body->SetAngularVelocity(static_cast<float>(rate));
        const double v = f.speed / kMetresPerUnit;
        f.body->SetLinearVelocity(
            b2Vec2(static_cast<float>(v * std::cos(angle + 0.5 * rate * dt)),
                   static_cast<float>(v * std::sin(angle + 0.5 * rate * dt))) +
            f.wind);
      }
      world.Step(static_cast<float>(dt), 1, 1);
      for (int i = 0; i < count; ++i)
        record(k + 1, i, flights[static_cast<std::size_t>(i)].body->GetPosition());
    }
  }

  MotionParams p_;
};

class MotionFamily final : public Family {
 public:
  std::string_view name() const override { return "motion"; }
  bool moving() const override { return true; }
  InstancePtr instance(std::uint64_t seed) const override {
    Rng rng(streamSeed("family/motion", seed));
    MotionParams p;
    p.heading = uniform(rng, -std::numbers::pi, std::numbers::pi);
    p.speed = uniform(rng, 50.0, 70.0);
    p.speed_sd = uniform(rng, 2.0, 5.0);
    p.heading_sd = uniform(rng, 2.0, 5.0) * std::numbers::pi / 180.0;
    p.straight = uniform(rng, 5.0, 15.0);
    p.turn_rate = uniform(rng, 0.03, 0.06) * (uniform(rng, 0.0, 1.0) < 0.5 ? -1.0 : 1.0);
    p.horizon = uniform(rng, 20.0, 40.0);
    p.wind_sd = uniform(rng, 1.0, 3.0);
    p.turn_rate_sd = uniform(rng, 0.1, 0.3);
    return std::make_shared<MotionInstance>(p);
  }
};

}  // namespace

FamilyPtr makeMotionFamily() {
  return std::make_shared<MotionFamily>();
}

}  // namespace obspace::scenarios::detail
