#include "shapes.hpp"

#include <obspace/obstacle_space/error.hpp>

#include <cmath>
#include <numbers>

namespace obspace::collision::detail {
std::shared_ptr<std::vector<int>> prismFaces(int n) {
  auto faces = std::make_shared<std::vector<int>>();
  faces->reserve(static_cast<std::size_t>(2 * (n + 1) + 5 * n));
  faces->push_back(n);  // top, counter-clockwise seen from above (outside)
  for (int k = 0; k < n; ++k)
    faces->push_back(k);
  faces->push_back(n);  // bottom, reversed
  for (int k = n - 1; k >= 0; --k)
    faces->push_back(n + k);
  for (int k = 0; k < n; ++k) {  // sides, counter-clockwise seen from outside
    const int a = k, b = (k + 1) % n;
    faces->insert(faces->end(), {4, a, n + a, n + b, b});
  }
  return faces;
}

double lastFreeFraction(const std::function<bool(double)>& free_up_to) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi);
    bool free = false;
    try {
      free = free_up_to(mid);
    } catch (const InvalidInput&) {  // a prefix the field cannot answer for: not free
    }
    (free ? lo : hi) = mid;
  }
  return lo;
}

std::vector<Point2> discPolygon(const Point2& c, double r) {
  const double R = r / std::cos(std::numbers::pi / kDiscSides);
  std::vector<Point2> v;
  v.reserve(kDiscSides);
  for (int k = 0; k < kDiscSides; ++k) {
    const double t = 2.0 * std::numbers::pi * k / kDiscSides;
    v.push_back(c + R * Point2(std::cos(t), std::sin(t)));
  }
  return v;
}

std::shared_ptr<fcl::Convexd> makeSweptDisc(const Point2& a, double za, const Point2& b, double zb,
                                            double r) {
  // prismFaces' layout: top ring (at b) 0..n-1, bottom ring (at a) n..2n-1; the side faces are
  // parallelograms, planar because the top ring is the bottom one translated.
  constexpr int n = kDiscSides;
  const std::vector<Point2> ring = discPolygon(Point2::Zero(), r);
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  vertices->reserve(2 * n);
  for (const Point2& v : ring)
    vertices->emplace_back(b.x() + v.x(), b.y() + v.y(), zb);
  for (const Point2& v : ring)
    vertices->emplace_back(a.x() + v.x(), a.y() + v.y(), za);
  return std::make_shared<fcl::Convexd>(vertices, n + 2, prismFaces(n), /*throw_if_invalid=*/false);
}

}  // namespace obspace::collision::detail
