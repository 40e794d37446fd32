#pragma once
// Internal: FCL shapes and search helpers shared by the planar and the space-time layers.

#include <functional>
#include <memory>
#include <vector>

#include <fcl/fcl.h>

#include <obspace/obstacle_space/polygon.hpp>

namespace obspace::collision::detail {

/// Sides of the polygon that stands for the ego's disc.
constexpr int kDiscSides = 16;

/// The disc of radius r about c as a circumscribed regular polygon (it contains the disc).
std::vector<Point2> discPolygon(const Point2& c, double r);

/// Faces of a closed prism over an n-gon whose vertices are numbered top ring 0..n-1 and bottom
/// ring n..2n-1 (same order): the top counter-clockwise seen from above, the bottom reversed, one
/// quad per side, each counter-clockwise seen from outside (FCL's Convex face list layout).
std::shared_ptr<std::vector<int>> prismFaces(int n);

/// The largest fraction f in [0, 1] with free_up_to(f) true, by bisection (30 halvings, so within
/// 1e-9 of the boundary), given free_up_to(0) true and free_up_to(1) false; free_up_to must be
/// monotone (a prefix of a free motion is free). An InvalidInput from free_up_to (a prefix the
/// field cannot answer for) counts as false; any other exception propagates.
double lastFreeFraction(const std::function<bool(double)>& free_up_to);

/// The ego disc of radius r swept straight from a at height za to b at height zb > za: an oblique
/// prism over the circumscribed disc polygon (not validated: it is closed by construction).
std::shared_ptr<fcl::Convexd> makeSweptDisc(const Point2& a, double za, const Point2& b, double zb,
                                            double r);

}  // namespace obspace::collision::detail
