#pragma once
// Internal: FCL shapes of the ego shared by the planar and the space-time layers.

#include <memory>
#include <vector>

#include <fcl/fcl.h>

#include <obspace/obstacle_space/polygon.hpp>

namespace obspace::planning::detail {

/// Sides of the polygon that stands for the ego's disc.
constexpr int kDiscSides = 16;

/// The disc of radius r about c as a circumscribed regular polygon (it contains the disc).
std::vector<Point2> discPolygon(const Point2& c, double r);

/// The ego disc of radius r swept straight from a at height za to b at height zb > za: an oblique
/// prism over the circumscribed disc polygon (not validated: it is closed by construction).
std::shared_ptr<fcl::Convexd> makeSweptDisc(const Point2& a, double za, const Point2& b, double zb,
                                            double r);

}  // namespace obspace::planning::detail
