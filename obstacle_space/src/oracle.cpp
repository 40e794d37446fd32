#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/oracle.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace obspace {
namespace {

// The densest cells of the grid holding at least `mass` of the KDE's mass (cellsByWeight order).
std::vector<int> regionCells(const KdeGrid& grid, const std::vector<int>& order, double mass) {
  std::vector<int> cells;
  double sum = 0.0;
  for (int c : order) {
    if (sum >= mass)
      break;
    cells.push_back(c);
    sum += grid.weights()[static_cast<std::size_t>(c)];
  }
  return cells;
}

// The convex hull of the cells' corners, in the world.
ConvexPolygon cellsHull(const KdeGrid& grid, const std::vector<int>& cells) {
  std::vector<Point2> corners;
  corners.reserve(4 * cells.size());
  const int n = grid.size();
  for (int c : cells) {
    const int i = c / n, j = c % n;
    for (int di = 0; di <= 1; ++di) {
      for (int dj = 0; dj <= 1; ++dj) {
        const Point2 q(grid.lo().x() + (i + di) * grid.cell().x(),
                       grid.lo().y() + (j + dj) * grid.cell().y());
        corners.push_back(grid.frame().toWorld(q));
      }
    }
  }
  return ConvexPolygon::convexHull(corners);
}

// The 4-connected components of the cells, heaviest first.
std::vector<std::vector<int>> components(const KdeGrid& grid, const std::vector<int>& cells) {
  const int n = grid.size();
  std::vector<int> label(static_cast<std::size_t>(n) * n, -2);  // -2: not in the region
  for (int c : cells)
    label[static_cast<std::size_t>(c)] = -1;
  std::vector<std::vector<int>> out;
  for (int start : cells) {
    if (label[static_cast<std::size_t>(start)] != -1)
      continue;
    const int id = static_cast<int>(out.size());
    out.emplace_back();
    std::vector<int> stack{start};
    label[static_cast<std::size_t>(start)] = id;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      out.back().push_back(c);
      const int i = c / n, j = c % n;
      const int next[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& [a, b] : next) {
        if (a < 0 || b < 0 || a >= n || b >= n)
          continue;
        int& l = label[static_cast<std::size_t>(a) * n + b];
        if (l == -1) {
          l = id;
          stack.push_back(a * n + b);
        }
      }
    }
  }
  auto mass = [&](const std::vector<int>& comp) {
    double m = 0.0;
    for (int c : comp)
      m += grid.weights()[static_cast<std::size_t>(c)];
    return m;
  };
  std::stable_sort(out.begin(), out.end(),
                   [&](const auto& a, const auto& b) { return mass(a) > mass(b); });
  return out;
}

// Keeps a highest-density candidate if it is smaller than the best so far.
void consider(OracleRegion& best, ObstacleSpace candidate, double level, double bandwidth) {
  if (candidate.area() < best.space.area()) {
    best.space = std::move(candidate);
    best.source = "hdr";
    best.level = level;
    best.bandwidth_scale = bandwidth;
  }
}

}  // namespace

void validate(const OracleOptions& o) {
  validate(o.kde);
  if (o.levels < 1 || o.levels > 1000)
    throw InvalidInput("oracle: levels must be in [1, 1000]");
  if (o.max_parts < 1 || o.max_parts > 10)
    throw InvalidInput("oracle: max_parts must be in [1, 10]");
  if (o.bandwidth_scales.empty() || o.bandwidth_scales.front() != 1.0)
    throw InvalidInput("oracle: the bandwidth factors must start with 1 (kde's own)");
  for (const double b : o.bandwidth_scales) {
    if (!(b > 0.0) || !std::isfinite(b))
      throw InvalidInput("oracle: bandwidth factors must be > 0");
  }
}

ObstacleSpace scaledToShare(const ObstacleSpace& space, const PointMatrix& points, double alpha) {
  requireAlpha(alpha);
  const Eigen::Index n = points.rows();
  if (n < 1)
    throw InvalidInput("scaledToShare: no points");
  std::vector<double> g(static_cast<std::size_t>(n));
  for (Eigen::Index r = 0; r < n; ++r)
    g[static_cast<std::size_t>(r)] = space.gauge(points.row(r).transpose());
  // The k-th smallest gauge, k = ceil(alpha n) (alpha n within rounding of an integer counts as
  // that integer).
  const auto k = static_cast<std::size_t>(
      std::clamp<double>(std::ceil(alpha * static_cast<double>(n) - 1e-9), 1.0, double(n)) - 1.0);
  std::nth_element(g.begin(), g.begin() + static_cast<long>(k), g.end());
  const double s = g[k] * (1.0 + 1e-9);  // the k-th point on the boundary, inside
  if (!(s > 0.0) || !std::isfinite(s))
    throw InvalidInput("scaledToShare: the points sit at the parts' centroids");
  return space.scaled(s);
}

OracleRegions oracleRegions(const Samples& truth, double alpha, const OracleOptions& options) {
  requireAlpha(alpha);
  validate(options);
  if (truth.size() < kOracleMinSamples)
    throw InvalidInput("oracle: needs at least " + std::to_string(kOracleMinSamples) +
                       " samples of the truth, got " + std::to_string(truth.size()));
  const PointMatrix& pts = truth.points();
  const Frame frame = Frame::principalAxes(truth);
  const ObstacleSpace parallelogram =
      scaledToShare(OptimalGenerator(options.optimal).generate(truth, alpha), pts, alpha);
  OracleRegions out{{parallelogram, "parallelogram"}, {parallelogram, "parallelogram"}};
  out.single.parallelogram_area = parallelogram.area();
  const FftPlanCache plans;  // one transform size per bandwidth
  for (const double bandwidth : options.bandwidth_scales) {
    KdeOptions kde = options.kde;
    kde.bandwidth_scale *= bandwidth;
    const KdeGrid grid(truth, frame, kde, &plans);
    const std::vector<int> order = grid.cellsByWeight();
    for (int k = 0; k < options.levels; ++k) {
      const double level =
          options.levels == 1 ? alpha : alpha * (1.0 - 0.5 * k / (options.levels - 1.0));
      const std::vector<int> cells = regionCells(grid, order, level);
      const ConvexPolygon hull = cellsHull(grid, cells);
      if (k == 0 && bandwidth == 1.0) {
        out.single.hdr_area = static_cast<double>(cells.size()) * grid.cellArea();  // hdrArea
        out.single.hdr_hull_area = hull.area();
      }
      const ObstacleSpace one = scaledToShare(hull, pts, alpha);
      consider(out.single, one, level, bandwidth);
      consider(out.multi, one, level, bandwidth);
      if (options.max_parts < 2)
        continue;
      const std::vector<std::vector<int>> parts = components(grid, cells);
      std::vector<ConvexPolygon> hulls;
      for (std::size_t p = 0; p < parts.size() && static_cast<int>(p) < options.max_parts; ++p) {
        hulls.push_back(cellsHull(grid, parts[p]));
        if (hulls.size() >= 2)
          consider(out.multi, scaledToShare(ObstacleSpace(hulls), pts, alpha), level, bandwidth);
      }
    }
  }
  out.multi.hdr_area = out.single.hdr_area;
  out.multi.hdr_hull_area = out.single.hdr_hull_area;
  out.multi.parallelogram_area = out.single.parallelogram_area;
  return out;
}

Identity oracleIdentity(bool multi_part, const OracleOptions& o) {
  Identity id(multi_part ? "multi-oracle" : "oracle");
  std::ostringstream bandwidths;
  for (std::size_t k = 0; k < o.bandwidth_scales.size(); ++k)
    bandwidths << (k ? "," : "") << o.bandwidth_scales[k];
  id.add("grid", o.kde.grid_size).add("levels", o.levels).add("bandwidth_scales", bandwidths.str());
  if (multi_part)
    id.add("max_parts", o.max_parts);
  return id;
}

}  // namespace obspace
