// behavior family: departures from one runway over several SIDs; a GMM fitted by EM to a history
// of time-stamped tracks, conditioned on the query time by Gaussian Mixture Regression.

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <obspace/obstacle_space/error.hpp>

#include <obspace/scenarios/gmm.hpp>

#include "families.hpp"
#include "random.hpp"

namespace obspace::scenarios::detail {
namespace {

constexpr double kTurnRadius = 1500.0;  // m: a standard-rate turn (3 deg/s) at about 80 m/s
constexpr int kHistory = 400;           // departures in the history
constexpr double kTrackStep = 5.0;      // s between track points
constexpr double kTrackEnd = 150.0;     // s
constexpr int kComponentsPerRoute = 6;  // GMM components per SID

struct Route {
  double turn_at;     // m along track where the turn starts
  double turn_angle;  // rad, signed (left positive)
  double probability;
};

struct BehaviorParams {
  double runway_heading;  // rad
  std::vector<Route> routes;
  double speed;       // m/s, mean ground speed
  double speed_sd;    // m/s
  double lateral_sd;  // m, cross-track offset of a departure
  double timing_sd;   // s, take-off time jitter
  double query_time;  // s after the nominal take-off
};

// Position and unit tangent at along-track distance s of a route: straight, arc, straight.
std::pair<Point2, Point2> along(const BehaviorParams& p, const Route& r, double s) {
  const Point2 u(std::cos(p.runway_heading), std::sin(p.runway_heading));
  const Point2 left(-u.y(), u.x());
  if (s <= r.turn_at)
    return {s * u, u};
  const double arc = kTurnRadius * std::abs(r.turn_angle);
  const double sign = r.turn_angle >= 0.0 ? 1.0 : -1.0;
  const Point2 centre = r.turn_at * u + sign * kTurnRadius * left;
  const double phi = std::min(s - r.turn_at, arc) / kTurnRadius;
  const double psi = p.runway_heading + sign * phi;
  const Point2 tangent(std::cos(psi), std::sin(psi));
  const Point2 pos = centre - sign * kTurnRadius * Point2(-tangent.y(), tangent.x());
  if (s <= r.turn_at + arc)
    return {pos, tangent};
  return {pos + (s - r.turn_at - arc) * tangent, tangent};
}

// One departure: a SID flown at its own speed, with a constant cross-track offset and a take-off
// time jitter.
struct Departure {
  const Route* route;
  double speed, offset, t0;
  Point2 position(const BehaviorParams& p, double t) const {
    const auto [pos, tangent] = along(p, *route, std::max(0.0, speed * (t - t0)));
    return pos + offset * Point2(-tangent.y(), tangent.x());
  }
};

class BehaviorInstance final : public Instance {
 public:
  BehaviorInstance(BehaviorParams p, std::uint64_t seed) : p_(std::move(p)) {
    // History: each departure picks a SID by its probability, flies it at its own speed, with a
    // constant cross-track offset and a take-off time jitter; one track point every 5 s.
    Rng rng(streamSeed("family/behavior/history", seed));
    const int points = static_cast<int>(kTrackEnd / kTrackStep) + 1;
    Eigen::MatrixXd data(kHistory * points, 3);
    Eigen::Index row = 0;
    for (int f = 0; f < kHistory; ++f) {
      const Departure d = depart(rng);
      for (int k = 0; k < points; ++k) {
        const double t = k * kTrackStep;
        const Point2 q = d.position(p_, t);
        data.row(row++) << t, q.x(), q.y();
      }
    }
    EmOptions em;
    em.components = kComponentsPerRoute * static_cast<int>(p_.routes.size());
    em.seed = streamSeed("family/behavior/em", seed);
    joint_ = fitGmm(data, em);
    prediction_ = condition(joint_, Eigen::VectorXd::Constant(1, p_.query_time));
  }

  PointMatrix sample(Eigen::Index n, Rng& rng) const override {
    return sampleMixture2d(prediction_, n, rng);
  }

  bool moving() const override { return true; }

  // The GMR predictor conditioned on t: only times inside the history's span are served.
  PointMatrix sampleAt(double t, Eigen::Index n, Rng& rng) const override {
    if (!(t >= 0.0 && t <= kTrackEnd))
      throw InvalidInput("behavior: the prediction time must lie in [0, " +
                         std::to_string(static_cast<int>(kTrackEnd)) + "] s (got " +
                         std::to_string(t) + ")");
    return sampleMixture2d(condition(joint_, Eigen::VectorXd::Constant(1, t)), n, rng);
  }

  // A realisation is a fresh departure of the generative model the history was drawn from (not
  // of the GMR): the predictor's model error is part of what a flight tests.
  std::vector<PointMatrix> realise(const std::vector<double>& times, Eigen::Index n,
                                   Rng& rng) const override {
    std::vector<PointMatrix> out(times.size(), PointMatrix(n, 2));
    for (Eigen::Index i = 0; i < n; ++i) {
      const Departure d = depart(rng);
      for (std::size_t k = 0; k < times.size(); ++k)
        out[k].row(i) = d.position(p_, times[k]).transpose();
    }
    return out;
  }

  std::string describe() const override {
    nlohmann::json routes = nlohmann::json::array();
    for (const Route& r : p_.routes) {
      routes.push_back({{"turn_at_m", r.turn_at},
                        {"turn_angle_rad", r.turn_angle},
                        {"probability", r.probability}});
    }
    return nlohmann::json{{"family", "behavior"},
                          {"runway_heading_rad", p_.runway_heading},
                          {"routes", routes},
                          {"speed_mps", p_.speed},
                          {"speed_sd_mps", p_.speed_sd},
                          {"lateral_sd_m", p_.lateral_sd},
                          {"timing_sd_s", p_.timing_sd},
                          {"query_time_s", p_.query_time},
                          {"gmm_components", joint_.size()},
                          {"gmr_components", prediction_.size()}}
        .dump();
  }

  Sketch sketch() const override {
    Sketch s;
    for (const Route& r : p_.routes) {
      std::vector<Point2> path;
      for (double d = 0.0; d <= p_.speed * kTrackEnd; d += 100.0)
        path.push_back(along(p_, r, d).first);
      s.paths.push_back(std::move(path));
    }
    s.markers.push_back(Point2::Zero());
    return s;
  }

  /// The GMR prediction at the query time (a 2-D mixture).
  const GaussianMixture& prediction() const { return prediction_; }

 private:
  // Draws in the order the history always has: route, speed, offset, jitter.
  Departure depart(Rng& rng) const {
    std::normal_distribution<double> z(0.0, 1.0);
    Departure d;
    d.route = &pickRoute(uniform(rng, 0.0, 1.0));
    d.speed = truncatedNormal(rng, p_.speed, p_.speed_sd);
    d.offset = p_.lateral_sd * z(rng);
    d.t0 = p_.timing_sd * z(rng);
    return d;
  }

  const Route& pickRoute(double u) const {
    for (const Route& r : p_.routes) {
      if ((u -= r.probability) <= 0.0)
        return r;
    }
    return p_.routes.back();
  }

  BehaviorParams p_;
  GaussianMixture joint_;
  GaussianMixture prediction_;
};

class BehaviorFamily final : public Family {
 public:
  std::string_view name() const override { return "behavior"; }
  bool moving() const override { return true; }
  InstancePtr instance(std::uint64_t seed) const override {
    Rng rng(streamSeed("family/behavior", seed));
    BehaviorParams p;
    p.runway_heading = uniform(rng, -std::numbers::pi, std::numbers::pi);
    const int k = 2 + static_cast<int>(uniform(rng, 0.0, 3.0));  // 2, 3 or 4 SIDs
    double total = 0.0;
    for (int i = 0; i < k; ++i) {
      Route r;
      r.turn_at = uniform(rng, 3000.0, 8000.0);
      r.turn_angle =
          (-100.0 + 200.0 * (i + 0.5) / k + uniform(rng, -10.0, 10.0)) * std::numbers::pi / 180.0;
      r.probability = uniform(rng, 0.5, 1.5);
      total += r.probability;
      p.routes.push_back(r);
    }
    for (Route& r : p.routes)
      r.probability /= total;
    p.speed = uniform(rng, 70.0, 90.0);
    p.speed_sd = uniform(rng, 3.0, 6.0);
    p.lateral_sd = uniform(rng, 100.0, 250.0);
    p.timing_sd = uniform(rng, 2.0, 6.0);
    p.query_time = uniform(rng, 60.0, 120.0);
    return std::make_shared<BehaviorInstance>(std::move(p), seed);
  }
};

}  // namespace

FamilyPtr makeBehaviorFamily() {
  return std::make_shared<BehaviorFamily>();
}

}  // namespace obspace::scenarios::detail
