#pragma once
// The colours the pictures share: one per method (PNG, SVG and the HTML viewer) and the time key.

#include <algorithm>
#include <cstddef>

namespace obspace::cli {

struct Colour {
  double r, g, b;
};

/// One colour per method, in the order of the report's rows (cycled).
inline constexpr Colour kPalette[] = {{0.84, 0.15, 0.16}, {0.12, 0.47, 0.71}, {0.17, 0.63, 0.17},
                                      {0.58, 0.40, 0.74}, {1.00, 0.50, 0.05}, {0.55, 0.34, 0.29},
                                      {0.89, 0.47, 0.76}, {0.09, 0.75, 0.81}};

inline const Colour& methodColour(std::size_t m) {
  return kPalette[m % std::size(kPalette)];
}

/// Time in [0, 1] to a colour (viridis-like: dark purple, teal, yellow).
inline Colour timeColour(double u) {
  u = std::clamp(u, 0.0, 1.0);
  const Colour a{0.27, 0.00, 0.33}, b{0.13, 0.57, 0.55}, c{0.99, 0.91, 0.14};
  auto mix = [](const Colour& p, const Colour& q, double f) {
    return Colour{p.r + f * (q.r - p.r), p.g + f * (q.g - p.g), p.b + f * (q.b - p.b)};
  };
  return u < 0.5 ? mix(a, b, 2.0 * u) : mix(b, c, 2.0 * u - 1.0);
}

}  // namespace obspace::cli
