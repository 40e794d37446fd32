#pragma once
// Test and benchmark helpers: seeded distributions with known answers (target
// obspace_test_support, used by tests/ and apps/bench/).

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <obspace/obstacle_space/obstacle_space.hpp>

namespace obspace::test {

/// True in the sanitizer builds (the `debug` preset's ASan + UBSan, the `tsan` preset), where the
/// few longest tests run on fewer or smaller cases (docs/reliability.md says which).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

/// motion_crossing as YAML text (two aircraft across a 2 km corridor, STRRTstar at 20,000
/// iterations a run), holonomic or fixed_wing, with extra top-level keys.
inline std::string crossingScene(const std::string& model, const std::string& extra,
                                 int repetitions = 1, int episodes = 3) {
  std::string ego =
      "  start: [-900, 0]\n  goal: [900, 0]\n  speed: 40\n  separation: 40\n"
      "  acceleration: 10\n  goal_tolerance: 25\n";
  if (model == "fixed_wing")
    ego += "  model: fixed_wing\n  min_speed: 25\n  turn_radius: 150\n";
  return "name: cl\nalpha: 0.9\nworld: {x: [-1000, 1000], y: [-1000, 1000]}\nego:\n" + ego +
         "time: {horizon: 70, slice: 2.5}\n"
         "planner: {name: STRRTstar, iterations: 20000, repetitions: " +
         std::to_string(repetitions) + "}\nepisodes: " + std::to_string(episodes) + "\n" + extra +
         "obstacles:\n"
         "  - {family: motion, instance: 6, position: [-250, -1300], rotation: 90, "
         "time_offset: 3, visible: 100}\n"
         "  - {family: motion, instance: 4, position: [350, 1500], rotation: -90, "
         "time_offset: 3, visible: 100}\n";
}

/// The axis-aligned square with lower-left corner (x0, y0).
inline ConvexPolygon square(double x0, double y0, double side) {
  return ConvexPolygon(
      {Point2(x0, y0), Point2(x0 + side, y0), Point2(x0 + side, y0 + side), Point2(x0, y0 + side)});
}

/// n draws of N(mean, cov), seeded.
inline PointMatrix gaussian(Eigen::Index n, const Point2& mean, const Eigen::Matrix2d& cov,
                            std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  const Eigen::Matrix2d L = cov.llt().matrixL();
  PointMatrix p(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double a = z(rng);
    const double b = z(rng);
    p.row(i) = (mean + L * Point2(a, b)).transpose();
  }
  return p;
}

/// A skewed two-lobe mixture [m] (not Gaussian), seeded.
inline PointMatrix mixture(Eigen::Index n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  std::bernoulli_distribution lobe(0.35);
  PointMatrix p(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool second = lobe(rng);
    const double a = z(rng), b = z(rng);
    p(i, 0) = second ? 30.0 + 6.0 * a : 10.0 * a + 3.0 * b;
    p(i, 1) = second ? 12.0 + 4.0 * b : 2.0 * a + 5.0 * b;
  }
  return p;
}

inline double normalCdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

/// Inverse of normalCdf by bisection (|error| < 1e-12).
inline double normalQuantile(double p) {
  double lo = -40.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (normalCdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The correlated covariance used by the analytic tests: sigma 8 m and 3 m, major axis at 30 deg.
inline Eigen::Matrix2d correlatedCov() {
  const double t = 30.0 * std::numbers::pi / 180.0;
  Eigen::Matrix2d R;
  R << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
  return R * Eigen::Vector2d(64.0, 9.0).asDiagonal() * R.transpose();
}

}  // namespace obspace::test
