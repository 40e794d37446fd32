#pragma once
// Internal: small sampling helpers shared by the families.

#include <cmath>
#include <numbers>
#include <random>

#include <obspace/scenarios/family.hpp>

namespace obspace::scenarios::detail {

inline double uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

/// N(mean, sd^2) truncated to mean +- width * sd, by rejection (width 2: 95% accepted).
inline double truncatedNormal(Rng& rng, double mean, double sd, double width = 2.0) {
  std::normal_distribution<double> z(0.0, 1.0);
  for (;;) {
    const double v = z(rng);
    if (std::abs(v) <= width)
      return mean + sd * v;
  }
}

/// Angle wrapped to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a < 0.0)
    a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

}  // namespace obspace::scenarios::detail
