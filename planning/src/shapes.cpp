#include "shapes.hpp"

#include <cmath>

namespace obspace::planning::detail {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

std::vector<Point2> discPolygon(const Point2& c, double r) {
  const double R = r / std::cos(kPi / kDiscSides);
  std::vector<Point2> v;
  v.reserve(kDiscSides);
  for (int k = 0; k < kDiscSides; ++k) {
    const double t = 2.0 * kPi * k / kDiscSides;
    v.push_back(c + R * Point2(std::cos(t), std::sin(t)));
  }
  return v;
}

std::shared_ptr<fcl::Convexd> makeSweptDisc(const Point2& a, double za, const Point2& b, double zb,
                                            double r) {
  // Same face layout as makePrism: top ring (at b) 0..n-1, bottom ring (at a) n..2n-1; the side
  // faces are parallelograms, planar because the top ring is the bottom one translated.
  constexpr int n = kDiscSides;
  const std::vector<Point2> ring = discPolygon(Point2::Zero(), r);
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  vertices->reserve(2 * n);
  for (const Point2& v : ring)
    vertices->emplace_back(b.x() + v.x(), b.y() + v.y(), zb);
  for (const Point2& v : ring)
    vertices->emplace_back(a.x() + v.x(), a.y() + v.y(), za);
  auto faces = std::make_shared<std::vector<int>>();
  faces->reserve(2 * (n + 1) + 5 * n);
  faces->push_back(n);
  for (int k = 0; k < n; ++k)
    faces->push_back(k);
  faces->push_back(n);
  for (int k = n - 1; k >= 0; --k)
    faces->push_back(n + k);
  for (int k = 0; k < n; ++k) {
    const int p = k, q = (k + 1) % n;
    faces->insert(faces->end(), {4, p, n + p, n + q, q});
  }
  return std::make_shared<fcl::Convexd>(vertices, n + 2, faces, /*throw_if_invalid=*/false);
}

}  // namespace obspace::planning::detail
