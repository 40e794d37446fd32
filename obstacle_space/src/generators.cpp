#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generators.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>

#include "box_search.hpp"

namespace obspace {
namespace {

void requireFrames(int frames, const char* what) {
  if (frames < 1 || frames > 100000) {
    throw InvalidInput(std::string(what) + " frame count must be in [1, 100000], got " +
                       std::to_string(frames));
  }
}

// The smallest polygon from running `in_frame` over frameFamily(principal angle, count).
template <typename InFrame>
ConvexPolygon smallestOverFrames(const Samples& samples, int count, InFrame&& in_frame) {
  const Frame principal = Frame::principalAxes(samples);
  std::optional<ConvexPolygon> best;
  for (const Frame& frame : frameFamily(principal.theta(), count)) {
    ConvexPolygon candidate = in_frame(frame);
    if (!best || candidate.area() < best->area())
      best = std::move(candidate);
  }
  return *best;
}

}  // namespace

void addKdeIdentity(Identity& id, const KdeOptions& kde) {
  id.add("grid", kde.grid_size)
      .add("bandwidth_rule", kde.rule == BandwidthRule::kScott ? "scott" : "silverman")
      .add("bandwidth_scale", kde.bandwidth_scale)
      .add("padding", kde.padding);
}

// ---- bb -----------------------------------------------------------------------------------------

BoundingBoxGenerator::BoundingBoxGenerator(BbOptions options,
                                           std::shared_ptr<const FftPlanCache> plans)
    : options_(options), plans_(plans ? std::move(plans) : std::make_shared<const FftPlanCache>()) {
  validate(options_.kde);
}

Identity BoundingBoxGenerator::identity() const {
  Identity id("bb");
  addKdeIdentity(id, options_.kde);
  return id;
}

ConvexPolygon BoundingBoxGenerator::generate(const Samples& samples, double alpha) const {
  requireAlpha(alpha);
  const KdeGrid grid(samples, Frame::axisAligned(), options_.kde, plans_.get());
  const int n = grid.size();
  int i0 = n, j0 = n, i1 = -1, j1 = -1;
  double mass = 0.0;
  for (int c : grid.cellsByWeight()) {
    if (mass >= alpha)
      break;
    mass += grid.weights()[c];
    i0 = std::min(i0, c / n);
    i1 = std::max(i1, c / n);
    j0 = std::min(j0, c % n);
    j1 = std::max(j1, c % n);
  }
  return grid.boxPolygon(i0, j0, i1, j1);
}

// ---- ilp ----------------------------------------------------------------------------------------

IlpGenerator::IlpGenerator(IlpOptions options, std::shared_ptr<const FftPlanCache> plans)
    : options_(options), plans_(plans ? std::move(plans) : std::make_shared<const FftPlanCache>()) {
  validate(options_.kde);
  requireFrames(options_.frames, "ilp");
}

Identity IlpGenerator::identity() const {
  Identity id("ilp");
  addKdeIdentity(id, options_.kde);
  id.add("frames", options_.frames);
  return id;
}

ConvexPolygon IlpGenerator::generate(const Samples& samples, double alpha) const {
  requireAlpha(alpha);
  return smallestOverFrames(samples, options_.frames, [&](const Frame& frame) {
    const KdeGrid grid(samples, frame, options_.kde, plans_.get());
    const BoxApproxResult box = boxApprox(grid, alpha);
    return grid.boxPolygon(box.i0, box.j0, box.i1, box.j1);
  });
}

// ---- expert -------------------------------------------------------------------------------------

ExpertGenerator::ExpertGenerator(ExpertOptions options, std::shared_ptr<const FftPlanCache> plans)
    : options_(options), plans_(plans ? std::move(plans) : std::make_shared<const FftPlanCache>()) {
  validate(options_.kde);
  requireFrames(options_.frames, "expert");
  if (!std::isfinite(options_.tolerance) || options_.tolerance <= 0.0 ||
      options_.tolerance >= 0.5) {
    throw InvalidInput("expert tolerance must lie in (0, 0.5)");
  }
}

Identity ExpertGenerator::identity() const {
  Identity id("expert");
  addKdeIdentity(id, options_.kde);
  id.add("frames", options_.frames).add("tolerance", options_.tolerance);
  return id;
}

namespace {

// The box of Algorithm 1 as a continuous function of its stopping mass tau: between two
// consecutive distinct boxes (masses m_k < m_k+1) the edges move linearly with tau, so the box,
// and with it the coverage, grows monotonically in tau and can be bisected to sub-cell precision.
struct FrameBox {
  double a0, b0, a1, b1;  // frame-coordinate extent
};

class ContinuousBox {
 public:
  ContinuousBox(const KdeGrid& grid, const PointMatrix& q)
      : steps_(detail::boxSequence(grid)), lo_(grid.lo()), d_(grid.cell()), q_(q) {}

  FrameBox at(double tau) const {
    auto it = std::lower_bound(steps_.begin(), steps_.end(), tau,
                               [](const detail::BoxStep& s, double t) { return s.mass < t; });
    if (it == steps_.begin())
      return edges(steps_.front());
    if (it == steps_.end())
      return edges(steps_.back());
    const FrameBox a = edges(*(it - 1));
    const FrameBox b = edges(*it);
    const double t = (tau - (it - 1)->mass) / (it->mass - (it - 1)->mass);
    return FrameBox{a.a0 + t * (b.a0 - a.a0), a.b0 + t * (b.b0 - a.b0), a.a1 + t * (b.a1 - a.a1),
                    a.b1 + t * (b.b1 - a.b1)};
  }

  // The share of the samples (frame coordinates q) inside the box.
  double coverage(const FrameBox& box) const {
    const double* q0 = q_.col(0).data();
    const double* q1 = q_.col(1).data();
    const Eigen::Index n = q_.rows();
    Eigen::Index inside = 0;
    for (Eigen::Index s = 0; s < n; ++s)
      inside += (q0[s] >= box.a0) & (q0[s] <= box.a1) & (q1[s] >= box.b0) & (q1[s] <= box.b1);
    return static_cast<double>(inside) / static_cast<double>(n);
  }

 private:
  FrameBox edges(const detail::BoxStep& s) const {
    return FrameBox{lo_.x() + s.i0 * d_.x(), lo_.y() + s.j0 * d_.y(), lo_.x() + (s.i1 + 1) * d_.x(),
                    lo_.y() + (s.j1 + 1) * d_.y()};
  }
  std::vector<detail::BoxStep> steps_;
  Point2 lo_, d_;
  const PointMatrix& q_;
};

}  // namespace

ExpertSpace ExpertGenerator::tune(const Samples& samples, double alpha, const Frame& frame) const {
  requireAlpha(alpha);
  const KdeGrid grid(samples, frame, options_.kde, plans_.get());
  const PointMatrix q = frame.toFrame(samples.points());
  const ContinuousBox boxes(grid, q);
  double tau_lo = 0.0, tau_hi = 1.0;
  FrameBox best = boxes.at(tau_hi);
  double best_cov = boxes.coverage(best);
  double best_tau = tau_hi;
  for (int iter = 0; iter < 64; ++iter) {
    const double tau = 0.5 * (tau_lo + tau_hi);
    const FrameBox box = boxes.at(tau);
    const double cov = boxes.coverage(box);
    if (cov >= alpha) {
      best = box;
      best_cov = cov;
      best_tau = tau;
      tau_hi = tau;
      if (cov <= alpha + options_.tolerance)
        break;
    } else {
      tau_lo = tau;
    }
  }
  const Point2 corner = frame.toWorld(Point2(best.a0, best.b0));
  const Point2 e1 = frame.toWorld(Point2(best.a1 - best.a0, 0.0));
  const Point2 e2 = frame.toWorld(Point2(0.0, best.b1 - best.b0));
  return ExpertSpace{ConvexPolygon::parallelogram(corner, e1, e2), frame, best_cov, best_tau,
                     best_cov >= alpha && best_cov <= alpha + options_.tolerance};
}

ConvexPolygon ExpertGenerator::generate(const Samples& samples, double alpha) const {
  requireAlpha(alpha);
  return smallestOverFrames(samples, options_.frames, [&](const Frame& frame) {
    return tune(samples, alpha, frame).polygon;
  });
}

std::vector<ExpertSpace> ExpertGenerator::generateMany(const Samples& samples, double alpha,
                                                       int count, std::uint64_t seed) const {
  requireAlpha(alpha);
  std::vector<ExpertSpace> out;
  for (const Frame& frame : randomFrames(count, seed))
    out.push_back(tune(samples, alpha, frame));
  std::stable_sort(out.begin(), out.end(), [](const ExpertSpace& a, const ExpertSpace& b) {
    return a.polygon.area() < b.polygon.area();
  });
  return out;
}

// ---- optimal ------------------------------------------------------------------------------------

OptimalGenerator::OptimalGenerator(OptimalOptions options,
                                   std::shared_ptr<const FftPlanCache> plans)
    : options_(options), plans_(plans ? std::move(plans) : std::make_shared<const FftPlanCache>()) {
  validate(options_.kde);
  requireFrames(options_.frames, "optimal");
  if (options_.refine_starts < 0 || options_.refine_starts > options_.frames) {
    throw InvalidInput("optimal refine starts must be in [0, frames]");
  }
  if (options_.refine_evaluations < 1)
    throw InvalidInput("optimal refine evaluations must be >= 1");
}

Identity OptimalGenerator::identity() const {
  Identity id("optimal");
  addKdeIdentity(id, options_.kde);
  id.add("frames", options_.frames).add("refine", options_.refine_starts);
  id.add("refine_evaluations", options_.refine_evaluations);
  return id;
}

namespace {

// Compass search over (rotation, skew) from a start frame: at most `evaluations` boxes, the
// step halved whenever no neighbour improves; skew stays in [45, 90] deg, the frame family's
// range. box(frame) is the minimum-area box in a frame.
template <class BoxIn>
ConvexPolygon compassSearch(const Frame& start, double first_step, int evaluations, BoxIn box) {
  constexpr double kQuarterPi = Frame::kHalfPi / 2.0;
  double theta = start.theta(), skew = start.skew();
  ConvexPolygon here = box(start);
  double step = first_step;
  for (int evals = 0; evals < evaluations && step > 1e-3;) {
    bool moved = false;
    for (const auto& [dt, ds] : {std::pair{1.0, 0.0}, {-1.0, 0.0}, {0.0, 1.0}, {0.0, -1.0}}) {
      const double nt = theta + dt * step;
      const double ns = std::clamp(skew + ds * step, kQuarterPi, Frame::kHalfPi);
      if (ds != 0.0 && ns == skew)
        continue;
      ConvexPolygon candidate = box(Frame(nt, ns));
      ++evals;
      if (candidate.area() < here.area()) {
        here = std::move(candidate);
        theta = nt;
        skew = ns;
        moved = true;
        break;
      }
      if (evals >= evaluations)
        break;
    }
    if (!moved)
      step *= 0.5;
  }
  return here;
}

}  // namespace

ConvexPolygon OptimalGenerator::generate(const Samples& samples, double alpha) const {
  requireAlpha(alpha);
  auto boxIn = [&](const Frame& frame, const KdeOptions& kde) {
    const KdeGrid grid(samples, frame, kde, plans_.get());
    const BoxApproxResult box = minimumAreaBox(grid, alpha);
    return grid.boxPolygon(box.i0, box.j0, box.i1, box.j1);
  };
  if (options_.refine_starts == 0) {
    return smallestOverFrames(samples, options_.frames,
                              [&](const Frame& f) { return boxIn(f, options_.kde); });
  }
  // Coarse pass: every frame of the family on a grid of half the size.
  KdeOptions coarse = options_.kde;
  coarse.grid_size = std::max(16, options_.kde.grid_size / 2);
  const std::vector<Frame> frames =
      frameFamily(Frame::principalAxes(samples).theta(), options_.frames);
  std::vector<std::pair<double, std::size_t>> ranked;
  for (std::size_t k = 0; k < frames.size(); ++k)
    ranked.emplace_back(boxIn(frames[k], coarse).area(), k);
  std::sort(ranked.begin(), ranked.end());
  // Fine pass: compass search on the full grid from the best coarse frames, the first step
  // about half the family's spacing.
  const double spacing = std::sqrt(2.0 * Frame::kHalfPi * (Frame::kHalfPi / 2.0) / options_.frames);
  std::optional<ConvexPolygon> best;
  for (int s = 0; s < options_.refine_starts; ++s) {
    ConvexPolygon here = compassSearch(frames[ranked[static_cast<std::size_t>(s)].second],
                                       0.5 * spacing, options_.refine_evaluations,
                                       [&](const Frame& f) { return boxIn(f, options_.kde); });
    if (!best || here.area() < best->area())
      best = std::move(here);
  }
  return *best;
}

double OptimalGenerator::hdrArea(const Samples& samples, double alpha) const {
  return KdeGrid(samples, Frame::axisAligned(), options_.kde, plans_.get()).hdrArea(alpha);
}

// ---- gauss --------------------------------------------------------------------------------------

ConvexPolygon GaussGenerator::generate(const Samples& samples, double alpha) const {
  requireAlpha(alpha);
  return ellipseRectangle(samples, -2.0 * std::log1p(-alpha));  // chi-square, 2 degrees of freedom
}

ConvexPolygon ellipseRectangle(const Samples& samples, double r2) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(samples.covariance());
  const Eigen::Vector2d half = (r2 * eig.eigenvalues().array()).sqrt();
  const Eigen::Vector2d e1 = eig.eigenvectors().col(0) * half(0);
  const Eigen::Vector2d e2 = eig.eigenvectors().col(1) * half(1);
  return ConvexPolygon::parallelogram(samples.mean() - e1 - e2, 2.0 * e1, 2.0 * e2);
}

ConvexPolygon HotellingGenerator::generate(const Samples& samples, double alpha) const {
  requireAlpha(alpha);
  const double n = static_cast<double>(samples.size());
  // T^2 prediction region, p = 2: r^2 = p (n+1)(n-1) / (n (n-p)) F_{p,n-p}(alpha), and
  // F_{2,m}(alpha) = (m / 2) ((1 - alpha)^(-2/m) - 1).
  const double r2 = (n + 1.0) * (n - 1.0) / n * std::expm1(-2.0 / (n - 2.0) * std::log1p(-alpha));
  return ellipseRectangle(samples, r2);
}

int toleranceRank(int m, double alpha, double delta) {
  requireAlpha(alpha);
  if (!(delta > 0.0 && delta < 1.0))
    throw InvalidInput("delta must be in (0, 1)");
  // Binomial(m, alpha) CDF, accumulated in log space term by term.
  double cdf = 0.0;
  for (int r = 1; r <= m; ++r) {
    const int j = r - 1;
    const double log_term = std::lgamma(m + 1.0) - std::lgamma(j + 1.0) - std::lgamma(m - j + 1.0) +
                            j * std::log(alpha) + (m - j) * std::log1p(-alpha);
    cdf += std::exp(log_term);
    if (cdf >= 1.0 - delta)
      return r;
  }
  throw InvalidInput("tolerance: " + std::to_string(m) +
                     " calibration samples are too few for alpha " + std::to_string(alpha) +
                     " at delta " + std::to_string(delta));
}

ToleranceGenerator::ToleranceGenerator(ToleranceOptions options) : options_(options) {
  if (!(options_.delta > 0.0 && options_.delta < 1.0))
    throw InvalidInput("tolerance: delta must be in (0, 1)");
}

Identity ToleranceGenerator::identity() const {
  return Identity("tolerance").add("delta", options_.delta).add("seed", options_.seed);
}

ConvexPolygon ToleranceGenerator::generate(const Samples& samples, double alpha) const {
  requireAlpha(alpha);
  const PointMatrix& pts = samples.points();
  const Eigen::Index n = pts.rows();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::mt19937_64 rng(options_.seed);
  std::shuffle(order.begin(), order.end(), rng);
  // A third fits the shape, two thirds calibrate (alpha 0.95 at delta 0.05 needs 59).
  const Eigen::Index fit = std::max<Eigen::Index>(Samples::kMinCount, n / 3), m = n - fit;
  if (m < 1)
    throw InvalidInput("tolerance: too few samples to split");
  const int rank = toleranceRank(static_cast<int>(m), alpha, options_.delta);  // before any work
  PointMatrix half(fit, 2);
  for (Eigen::Index i = 0; i < fit; ++i)
    half.row(i) = pts.row(order[static_cast<std::size_t>(i)]);
  const ConvexPolygon shape = GaussGenerator().generate(Samples(half), alpha);
  std::vector<double> g;
  g.reserve(static_cast<std::size_t>(m));
  for (Eigen::Index i = fit; i < n; ++i)
    g.push_back(gauge(shape, Point2(pts.row(order[static_cast<std::size_t>(i)]).transpose())));
  std::nth_element(g.begin(), g.begin() + (rank - 1), g.end());
  // Points on the boundary count as inside: a hair above the gauge keeps the rank-th point in.
  return shape.scaled(std::max(g[static_cast<std::size_t>(rank - 1)], 1e-9) * (1.0 + 1e-12));
}

}  // namespace obspace
