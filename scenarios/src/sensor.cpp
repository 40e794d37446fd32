// sensor family: two adjacent circular obstacles measured by a noisy range sensor. The sensor
// takes poses around the pair and casts rays against the circles as Box2D fixtures; each hit
// point gets Gaussian noise.

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include <box2d/box2d.h>
#include <nlohmann/json.hpp>

#include "families.hpp"
#include "random.hpp"

namespace obspace::scenarios::detail {
namespace {

struct SensorParams {
  Point2 centre;       // m, midpoint of the pair
  double axis;         // rad, direction from circle 1 to circle 2
  double r1, r2, gap;  // m
  double range;        // m, distance of the sensor poses from the midpoint
  double arc_start;    // rad
  double arc_span;     // rad, poses spread over this arc
  int poses;
  double noise_sd;  // m, per axis
};

// Closest hit of a ray (b2World::RayCast reports fixtures in any order).
class ClosestHit final : public b2RayCastCallback {
 public:
  float ReportFixture(b2Fixture*, const b2Vec2& point, const b2Vec2&, float fraction) override {
    hit = true;
    where = point;
    return fraction;  // clip the ray here: only closer fixtures are reported after this
  }
  bool hit = false;
  b2Vec2 where{0.0f, 0.0f};
};

class SensorInstance final : public Instance {
 public:
  explicit SensorInstance(const SensorParams& p) : p_(p) {
    const Point2 u(std::cos(p.axis), std::sin(p.axis));
    // The pair spans 2 r1 + gap + 2 r2 along u, centred on p.centre.
    const double half = p.r1 + 0.5 * p.gap + p.r2;
    c1_ = p.centre + (p.r1 - half) * u;
    c2_ = c1_ + (p.r1 + p.gap + p.r2) * u;
    for (int k = 0; k < p.poses; ++k) {
      const double a = p.arc_start + p.arc_span * (p.poses == 1 ? 0.5 : k / double(p.poses - 1));
      poses_.push_back(p.centre + p.range * Point2(std::cos(a), std::sin(a)));
    }
  }

  PointMatrix sample(Eigen::Index n, Rng& rng) const override {
    // A world per call: two static bodies, so building it is cheap, and calls stay independent.
    b2World world(b2Vec2(0.0f, 0.0f));
    // Box2D works in float: rays are cast in coordinates relative to the pair's midpoint.
    for (const auto& [c, r] : {std::pair{c1_, p_.r1}, std::pair{c2_, p_.r2}}) {
      b2BodyDef def;
      def.position.Set(static_cast<float>(c.x() - p_.centre.x()),
                       static_cast<float>(c.y() - p_.centre.y()));
      b2Body* body = world.CreateBody(&def);
      b2CircleShape shape;
      shape.m_radius = static_cast<float>(r);
      body->CreateFixture(&shape, 0.0f);
    }
    std::uniform_int_distribution<int> pose(0, p_.poses - 1);
    std::normal_distribution<double> noise(0.0, p_.noise_sd);
    const double a1 = p_.r1 * p_.r1, a2 = p_.r2 * p_.r2;
    PointMatrix out(n, 2);
    for (Eigen::Index i = 0; i < n; ++i) {
      // Aim at a point uniform over the two discs: the ray always hits one of them.
      const Point2 from = poses_[static_cast<std::size_t>(pose(rng))] - p_.centre;
      const bool first = uniform(rng, 0.0, a1 + a2) < a1;
      const Point2 c = (first ? c1_ : c2_) - p_.centre;
      const double r = (first ? p_.r1 : p_.r2) * std::sqrt(uniform(rng, 0.0, 1.0));
      const double t = uniform(rng, 0.0, 2.0 * std::numbers::pi);
      const Point2 target = c + r * Point2(std::cos(t), std::sin(t));
      ClosestHit hit;
      world.RayCast(&hit, b2Vec2(static_cast<float>(from.x()), static_cast<float>(from.y())),
                    b2Vec2(static_cast<float>(target.x()), static_cast<float>(target.y())));
      const Point2 p = hit.hit ? Point2(hit.where.x, hit.where.y) : target;
      out(i, 0) = p_.centre.x() + p.x() + noise(rng);
      out(i, 1) = p_.centre.y() + p.y() + noise(rng);
    }
    return out;
  }

  Point2 anchor() const override { return p_.centre; }

  std::string describe() const override {
    return nlohmann::json{{"family", "sensor"},
                          {"centre_m", {p_.centre.x(), p_.centre.y()}},
                          {"axis_rad", p_.axis},
                          {"radii_m", {p_.r1, p_.r2}},
                          {"gap_m", p_.gap},
                          {"range_m", p_.range},
                          {"arc_start_rad", p_.arc_start},
                          {"arc_span_rad", p_.arc_span},
                          {"poses", p_.poses},
                          {"noise_sd_m", p_.noise_sd}}
        .dump();
  }

  Sketch sketch() const override {
    Sketch s;
    s.circles = {{c1_, p_.r1}, {c2_, p_.r2}};
    s.markers = poses_;
    return s;
  }

 private:
  SensorParams p_;
  Point2 c1_, c2_;
  std::vector<Point2> poses_;
};

class SensorFamily final : public Family {
 public:
  std::string_view name() const override { return "sensor"; }
  bool moving() const override { return false; }
  InstancePtr instance(std::uint64_t seed) const override {
    Rng rng(streamSeed("family/sensor", seed));
    SensorParams p;
    p.centre = Point2(uniform(rng, -50.0, 50.0), uniform(rng, -50.0, 50.0));
    p.axis = uniform(rng, 0.0, std::numbers::pi);
    p.r1 = uniform(rng, 0.5, 2.0);
    p.r2 = uniform(rng, 0.5, 2.0);
    p.gap = uniform(rng, 0.1, 1.0);
    p.range = uniform(rng, 6.0, 15.0);
    p.arc_start = uniform(rng, -std::numbers::pi, std::numbers::pi);
    p.arc_span =
        uniform(rng, std::numbers::pi / 3.0, std::numbers::pi);  // the sensor passes by on one side
    p.poses = 4 + static_cast<int>(uniform(rng, 0.0, 7.0));      // 4 to 10
    p.noise_sd = uniform(rng, 0.2, 0.6);
    return std::make_shared<SensorInstance>(p);
  }
};

}  // namespace

FamilyPtr makeSensorFamily() {
  return std::make_shared<SensorFamily>();
}

}  // namespace obspace::scenarios::detail
