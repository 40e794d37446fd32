#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generators.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace obspace {
namespace {

constexpr double kMinLevel = 0.05;  // a cluster allotted less than this is left uncovered
constexpr double kMaxLevel = 0.9999;

struct Clustering {
  std::vector<int> label;
  double sse = std::numeric_limits<double>::infinity();
};

/// Lloyd's k-means from the given centres (whitened coordinates), 50 rounds at most.
Clustering lloyd(const PointMatrix& z, std::vector<Point2> centres) {
  const Eigen::Index n = z.rows();
  const int k = static_cast<int>(centres.size());
  Clustering c;
  c.label.assign(static_cast<std::size_t>(n), -1);
  for (int round = 0; round < 50; ++round) {
    bool changed = false;
    c.sse = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      int best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (int j = 0; j < k; ++j) {
        const double d =
            (z.row(i).transpose() - centres[static_cast<std::size_t>(j)]).squaredNorm();
        if (d < bd)
          bd = d, best = j;
      }
      c.sse += bd;
      changed |= c.label[static_cast<std::size_t>(i)] != best;
      c.label[static_cast<std::size_t>(i)] = best;
    }
    if (!changed)
      break;
    std::vector<Point2> sum(static_cast<std::size_t>(k), Point2::Zero());
    std::vector<int> count(static_cast<std::size_t>(k), 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(c.label[static_cast<std::size_t>(i)]);
      sum[j] += z.row(i).transpose();
      ++count[j];
    }
    for (std::size_t j = 0; j < sum.size(); ++j) {
      if (count[j] > 0)
        centres[j] = sum[j] / count[j];
    }
  }
  return c;
}

/// Start centres: farthest-point (restart 0, from the point farthest from the mean) or seeded
/// k-means++ (restart >= 1).
std::vector<Point2> startCentres(const PointMatrix& z, int k, int restart, std::uint64_t seed) {
  const Eigen::Index n = z.rows();
  std::vector<double> d(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    d[static_cast<std::size_t>(i)] = z.row(i).squaredNorm();  // whitened: the mean is 0
  std::mt19937_64 rng(seed * 1000003ULL + static_cast<std::uint64_t>(restart * 31 + k));
  std::vector<Point2> centres;
  for (int j = 0; j < k; ++j) {
    std::size_t pick = 0;
    if (restart == 0) {
      pick = static_cast<std::size_t>(std::max_element(d.begin(), d.end()) - d.begin());
    } else if (j == 0) {
      pick = std::uniform_int_distribution<std::size_t>(0, d.size() - 1)(rng);
    } else {
      std::discrete_distribution<std::size_t> dist(d.begin(), d.end());
      pick = dist(rng);
    }
    centres.emplace_back(z.row(static_cast<Eigen::Index>(pick)).transpose());
    for (Eigen::Index i = 0; i < n; ++i) {
      const double di = (z.row(i).transpose() - centres.back()).squaredNorm();
      d[static_cast<std::size_t>(i)] = j == 0 ? di : std::min(d[static_cast<std::size_t>(i)], di);
    }
  }
  return centres;
}

/// The within-cluster levels minimising sum_j c_j (-ln(1 - a_j)) subject to sum_j w_j a_j = alpha
/// (Lagrange: a_j = 1 - c_j / (l w_j)); clusters below kMinLevel are dropped (level 0) and the
/// rest re-solved. Empty when no allocation reaches alpha.
std::vector<double> allocate(const std::vector<double>& w, const std::vector<double>& c,
                             double alpha) {
  std::vector<bool> active(w.size(), true);
  for (std::size_t round = 0; round <= w.size(); ++round) {
    double wsum = 0.0, csum = 0.0;
    for (std::size_t j = 0; j < w.size(); ++j) {
      if (active[j])
        wsum += w[j], csum += c[j];
    }
    if (!(wsum > alpha))
      return {};
    const double l = csum / (wsum - alpha);
    std::vector<double> a(w.size(), 0.0);
    bool dropped = false;
    for (std::size_t j = 0; j < w.size(); ++j) {
      if (!active[j])
        continue;
      a[j] = 1.0 - c[j] / (l * w[j]);
      if (a[j] < kMinLevel)
        active[j] = false, dropped = true;
    }
    if (!dropped) {
      for (double& x : a)
        x = std::min(x, kMaxLevel);
      return a;
    }
  }
  return {};
}

// The best of the seeded k-means starts on the whitened samples z whose every cluster holds at
// least min_size samples (sse infinite when none does).
Clustering bestClustering(const PointMatrix& z, int k, int restarts, std::uint64_t seed,
                          Eigen::Index min_size) {
  Clustering c;
  for (int restart = 0; restart <= restarts; ++restart) {
    Clustering here = lloyd(z, startCentres(z, k, restart, seed));
    std::vector<Eigen::Index> size(static_cast<std::size_t>(k), 0);
    for (int l : here.label)
      ++size[static_cast<std::size_t>(l)];
    if (*std::min_element(size.begin(), size.end()) >= min_size && here.sse < c.sse)
      c = std::move(here);
  }
  return c;
}

// A k-part candidate: its members and allocated levels, the parts with a positive level kept,
// and the area of its Gaussian proxy scaled to hold alpha of x (infinite when the clustering
// gives no candidate: a degenerate cluster, or no allocation).
struct Candidate {
  std::vector<std::vector<Eigen::Index>> members;
  std::vector<double> levels;
  double area = std::numeric_limits<double>::infinity();
  bool made = false;
};

Candidate candidateOf(const Clustering& c, int k, const PointMatrix& x, double alpha) {
  const Eigen::Index n = x.rows();
  std::vector<std::vector<Eigen::Index>> members(static_cast<std::size_t>(k));
  for (Eigen::Index i = 0; i < n; ++i)
    members[static_cast<std::size_t>(c.label[static_cast<std::size_t>(i)])].push_back(i);
  std::vector<double> w, cdet;
  std::vector<Samples> parts;
  try {
    for (const auto& m : members) {
      parts.emplace_back(x(m, Eigen::all));
      w.push_back(static_cast<double>(m.size()) / static_cast<double>(n));
      cdet.push_back(std::sqrt(std::max(parts.back().covariance().determinant(), 0.0)));
    }
  } catch (const InvalidInput&) {
    return {};  // a degenerate (collinear) cluster: no candidate
  }
  const std::vector<double> levels = allocate(w, cdet, alpha);
  if (levels.empty())
    return {};
  const GaussGenerator gauss;
  Candidate out;
  out.made = true;
  std::vector<ConvexPolygon> proxy;
  for (std::size_t j = 0; j < parts.size(); ++j) {
    if (levels[j] <= 0.0)
      continue;
    proxy.push_back(gauss.generate(parts[j], levels[j]));
    out.members.push_back(members[j]);
    out.levels.push_back(levels[j]);
  }
  const ObstacleSpace space(std::move(proxy));
  out.area = space.scaled(coverageScale(space, x, alpha, 0.02, 50.0)).area();
  return out;
}

}  // namespace

// ---- multi --------------------------------------------------------------------------------------

MultiPartGenerator::MultiPartGenerator(GeneratorPtr base, MultiOptions options)
    : base_(std::move(base)), options_(options) {
  if (!base_)
    throw InvalidInput("multi: no base method");
  if (options_.max_parts < 1 || options_.max_parts > 8)
    throw InvalidInput("multi: max_parts must be in [1, 8], got " +
                       std::to_string(options_.max_parts));
  if (!(options_.min_share > 0.0 && options_.min_share < 0.5))
    throw InvalidInput("multi: min_share must be in (0, 0.5)");
  if (!(options_.prefer_fewer > 0.0 && options_.prefer_fewer <= 1.0))
    throw InvalidInput("multi: prefer_fewer must be in (0, 1]");
  if (options_.kmeans_restarts < 0)
    throw InvalidInput("multi: kmeans_restarts must be >= 0");
}

Identity MultiPartGenerator::identity() const {
  Identity id("multi");
  id.add("parts", options_.max_parts)
      .add("prefer_fewer", options_.prefer_fewer)
      .add("min_share", options_.min_share)
      .add("kmeans_restarts", options_.kmeans_restarts)
      .add("seed", options_.seed);
  id.nest("base", base_->identity());
  return id;
}

MultiPlan MultiPartGenerator::plan(const Samples& samples, double alpha) const {
  requireAlpha(alpha);
  const PointMatrix& x = samples.points();
  const Eigen::Index n = x.rows();
  MultiPlan best;
  best.members.emplace_back(static_cast<std::size_t>(n));
  std::iota(best.members[0].begin(), best.members[0].end(), Eigen::Index{0});
  best.levels = {alpha};
  const GaussGenerator gauss;
  const ObstacleSpace whole(gauss.generate(samples, alpha));
  const double one = whole.scaled(coverageScale(whole, x, alpha, 0.02, 50.0)).area();
  best.proxy_areas.assign(static_cast<std::size_t>(options_.max_parts),
                          std::numeric_limits<double>::infinity());
  best.proxy_areas[0] = one;
  double best_area = one;
  if (options_.max_parts == 1)
    return best;

  // Whitening by the whole set's covariance: k-means then splits along the spread that matters.
  const Eigen::Matrix2d L = samples.covariance().llt().matrixL();
  const PointMatrix z = (L.triangularView<Eigen::Lower>().solve(
                             (x.rowwise() - samples.mean().transpose()).transpose()))
                            .transpose();
  const auto min_size = std::max<Eigen::Index>(
      base_->minSamples(), static_cast<Eigen::Index>(std::ceil(options_.min_share * n)));
  for (int k = 2; k <= options_.max_parts; ++k) {
    const Clustering c = bestClustering(z, k, options_.kmeans_restarts, options_.seed, min_size);
    if (!std::isfinite(c.sse))
      continue;
    Candidate candidate = candidateOf(c, k, x, alpha);
    if (!candidate.made)
      continue;
    best.proxy_areas[static_cast<std::size_t>(k - 1)] = candidate.area;
    if (candidate.area < options_.prefer_fewer * best_area) {
      best_area = candidate.area;
      best.members = std::move(candidate.members);
      best.levels = std::move(candidate.levels);
    }
  }
  return best;
}

ObstacleSpace MultiPartGenerator::generateSpace(const Samples& samples, double alpha) const {
  const MultiPlan p = plan(samples, alpha);
  if (p.members.size() == 1 && p.members[0].size() == static_cast<std::size_t>(samples.size()))
    return base_->generateSpace(samples, alpha);
  std::vector<ConvexPolygon> parts;
  for (std::size_t j = 0; j < p.members.size(); ++j)
    parts.push_back(
        base_->generate(Samples(samples.points()(p.members[j], Eigen::all)), p.levels[j]));
  return ObstacleSpace(std::move(parts));
}

ConvexPolygon MultiPartGenerator::generate(const Samples& samples, double alpha) const {
  return generateSpace(samples, alpha).hull();
}

}  // namespace obspace
