#pragma once
/// \file
/// The classical generators: bb, ilp (paper Algorithm 1), expert, optimal and gauss.

#include <cstdint>
#include <vector>

#include <obspace/obstacle_space/frame.hpp>
#include <obspace/obstacle_space/generator.hpp>

namespace obspace {

/// Adds a KDE's settings (grid, bandwidth rule and scale, padding) to an identity.
void addKdeIdentity(Identity& identity, const KdeOptions& kde);

/// Result of the paper's ILP heuristic (Algorithm 1) on one KDE grid.
struct BoxApproxResult {
  int i0, j0, i1, j1;  ///< the box, inclusive cell ranges along u and v
  double mass;         ///< KDE mass inside the box
  int iterations;      ///< cells taken, densest first
};

/// Paper Algorithm 1 (BoxApprox): start at the densest cell; take cells in decreasing weight,
/// growing the box to hold each; stop once the box holds mass_target of the total.
BoxApproxResult boxApprox(const KdeGrid& grid, double mass_target);

/// The exact minimum-area box of cells whose KDE mass is at least mass_target (2-D prefix sums
/// and a two-pointer sweep over columns for each pair of rows: O(N^3) for an N x N grid).
BoxApproxResult minimumAreaBox(const KdeGrid& grid, double mass_target);

/// Options of bb (its KDE; defaults in docs/method.md).
struct BbOptions {
  KdeOptions kde{};
};

/// bb: the axis-aligned bounding box of the KDE's alpha highest-density region (paper baseline).
class BoundingBoxGenerator final : public Generator {
 public:
  /// FFT plans from `plans` (a registry's, shared by the generators it makes; null: its own).
  explicit BoundingBoxGenerator(BbOptions options = {},
                                std::shared_ptr<const FftPlanCache> plans = nullptr);
  ConvexPolygon generate(const Samples& samples, double alpha) const override;
  std::string_view name() const override { return "bb"; }
  Identity identity() const override;
  const BbOptions& options() const { return options_; }

 private:
  BbOptions options_;
  std::shared_ptr<const FftPlanCache> plans_;
};

/// Options of ilp.
struct IlpOptions {
  KdeOptions kde{};
  int frames = 1;  ///< frames searched (1: the principal-axes rectangle), in [1, 100000]
};

/// ilp: paper Algorithm 1 with mass target alpha, in the principal-axes frame of the samples, or
/// the smallest result over frameFamily(principal angle, frames) when frames > 1.
class IlpGenerator final : public Generator {
 public:
  /// FFT plans from `plans` (a registry's, shared by the generators it makes; null: its own).
  explicit IlpGenerator(IlpOptions options = {},
                        std::shared_ptr<const FftPlanCache> plans = nullptr);
  ConvexPolygon generate(const Samples& samples, double alpha) const override;
  std::string_view name() const override { return "ilp"; }
  Identity identity() const override;
  const IlpOptions& options() const { return options_; }

 private:
  IlpOptions options_;
  std::shared_ptr<const FftPlanCache> plans_;
};

/// One fine-tuned expert parallelogram.
struct ExpertSpace {
  ConvexPolygon polygon;
  Frame frame;
  double coverage;        ///< share of the given samples inside
  double mass_target;     ///< the tuned Algorithm-1 stopping mass
  bool within_tolerance;  ///< coverage in [alpha, alpha + tolerance]
};

/// Options of expert.
struct ExpertOptions {
  KdeOptions kde{};
  int frames = 16;           ///< frames tried by generate(), the smallest kept; in [1, 100000]
  double tolerance = 0.005;  ///< coverage may exceed alpha by at most this; in (0, 0.5)
};

/// expert: the fine-tuned ILP heuristic that labels training data. Given many samples of the
/// true distribution it runs Algorithm 1 with an internal mass target tuned by bisection until
/// the polygon's coverage of those same samples is alpha (never below, at most `tolerance`
/// above where the grid allows; see docs/method.md).
class ExpertGenerator final : public Generator {
 public:
  /// FFT plans from `plans` (a registry's, shared by the generators it makes; null: its own).
  explicit ExpertGenerator(ExpertOptions options = {},
                           std::shared_ptr<const FftPlanCache> plans = nullptr);
  /// The smallest tuned parallelogram over frameFamily(principal angle, frames).
  ConvexPolygon generate(const Samples& samples, double alpha) const override;
  std::string_view name() const override { return "expert"; }
  Identity identity() const override;
  const ExpertOptions& options() const { return options_; }

  /// The tuned parallelogram in one frame.
  ExpertSpace tune(const Samples& samples, double alpha, const Frame& frame) const;
  /// count tuned parallelograms in randomFrames(count, seed), sorted by increasing area.
  std::vector<ExpertSpace> generateMany(const Samples& samples, double alpha, int count,
                                        std::uint64_t seed) const;

 private:
  ExpertOptions options_;
  std::shared_ptr<const FftPlanCache> plans_;
};

/// Options of optimal.
struct OptimalOptions {
  KdeOptions kde{};
  int frames = 48;              ///< frames of the coarse pass (frameFamily); in [1, 100000]
  int refine_starts = 2;        ///< best coarse frames refined on the full grid (0: exhaustive)
  int refine_evaluations = 10;  ///< boxes each refinement evaluates; >= 1
};

/// optimal: the reference "smallest convex quadrilateral with coverage alpha": the exact
/// minimum-area box of KDE mass >= alpha in a frame (minimumAreaBox), minimised over frames.
///
/// With options.refine_starts = 0 the frames are the first `frames` of frameFamily, each on the
/// full grid. With refine_starts > 0 (the default) the search is coarse-to-fine: those frames on a
/// grid of half the size, then a compass search over (rotation, skew) on the full grid from the
/// best refine_starts of them (docs/method.md measures its gap to an exhaustive search).
class OptimalGenerator final : public Generator {
 public:
  /// FFT plans from `plans` (a registry's, shared by the generators it makes; null: its own).
  explicit OptimalGenerator(OptimalOptions options = {},
                            std::shared_ptr<const FftPlanCache> plans = nullptr);
  ConvexPolygon generate(const Samples& samples, double alpha) const override;
  std::string_view name() const override { return "optimal"; }
  Identity identity() const override;
  const OptimalOptions& options() const { return options_; }
  /// Area [m^2] of the KDE's alpha highest-density region: a lower bound for any region
  /// holding KDE mass alpha, convex or not.
  double hdrArea(const Samples& samples, double alpha) const;

 private:
  OptimalOptions options_;
  std::shared_ptr<const FftPlanCache> plans_;
};

/// gauss: what most planners do today: fit the sample mean and covariance, take the chi-square
/// confidence ellipse for alpha (r^2 = -2 ln(1 - alpha), two degrees of freedom) and return its
/// tight rectangle along the principal axes.
class GaussGenerator final : public Generator {
 public:
  ConvexPolygon generate(const Samples& samples, double alpha) const override;
  std::string_view name() const override { return "gauss"; }
  Identity identity() const override { return Identity("gauss"); }
};

/// The principal-axes rectangle of the sample ellipse (x - mean)' S^-1 (x - mean) <= r2 (what
/// gauss and hotelling return, with their own r2).
ConvexPolygon ellipseRectangle(const Samples& samples, double r2);

/// hotelling: the Gaussian fit with the finite-sample Hotelling prediction scaling: the ellipse
/// (x - mean)' S^-1 (x - mean) <= r^2 with r^2 = (n + 1)(n - 1) / n * ((1 - alpha)^(-2/(n-2)) - 1),
/// the exact 2-D T^2 prediction region for one new draw of a Gaussian (chi-square's r^2 as
/// n -> infinity), and its principal-axes rectangle. It accounts for the estimated mean and
/// covariance, not for a non-Gaussian shape, and holds alpha on average, not with 1 - delta.
class HotellingGenerator final : public Generator {
 public:
  ConvexPolygon generate(const Samples& samples, double alpha) const override;
  std::string_view name() const override { return "hotelling"; }
  Identity identity() const override { return Identity("hotelling"); }
};

/// Settings of the multi-part generator; every field has a documented default.
struct MultiOptions {
  int max_parts = 3;          ///< most parts tried (1: the base method, unchanged)
  double min_share = 0.08;    ///< a part's cluster holds at least this share of the samples
  double prefer_fewer = 0.8;  ///< k parts beat fewer only below this fraction of their area
  int kmeans_restarts = 4;    ///< seeded k-means++ starts besides the farthest-point one
  std::uint64_t seed = 1;     ///< seed of the k-means++ starts
};

/// The partition a multi-part space is built from (what MultiPartGenerator::plan decides).
struct MultiPlan {
  std::vector<std::vector<Eigen::Index>> members;  ///< sample rows of each part's cluster
  std::vector<double> levels;                      ///< each part's within-cluster alpha
  std::vector<double> proxy_areas;                 ///< scored area per k = 1..max (inf: invalid)
};

/// multi: a union of up to max_parts convex parts for multimodal obstacles (docs/certificates.md).
///
/// 1. For k = 2..max_parts, k-means of the whitened samples (a farthest-point start and
///    kmeans_restarts seeded k-means++ starts, lowest within-cluster sum kept); a k whose smallest
///    cluster holds less than min_share of the samples (or fewer than 10) is not a candidate.
/// 2. Mass allocation: each cluster j (share w_j of the samples, Gaussian fit with
///    c_j = sqrt(det S_j)) gets the within-cluster level a_j that minimises the Gaussian model's
///    total area sum_j c_j (-ln(1 - a_j)) subject to sum_j w_j a_j = alpha: a_j = 1 - c_j / (l w_j)
///    with one multiplier l, clusters whose a_j would fall below 0.05 left uncovered.
/// 3. Choice of k: each candidate's Gaussian parts are scaled to hold alpha of the visible samples,
///    and the union areas compared; k parts replace fewer only below prefer_fewer of their area.
/// 4. The parts: the base method on each cluster's samples at its level. With k = 1 the space is
///    exactly the base method's polygon.
class MultiPartGenerator final : public Generator {
 public:
  MultiPartGenerator(GeneratorPtr base, MultiOptions options = {});
  ObstacleSpace generateSpace(const Samples& samples, double alpha) const override;
  /// The hull of generateSpace's parts (a single polygon holding the union).
  ConvexPolygon generate(const Samples& samples, double alpha) const override;
  std::string_view name() const override { return "multi"; }
  /// multi's options and its base's identity (keys "base.*").
  Identity identity() const override;
  Eigen::Index minSamples() const override { return base_->minSamples(); }
  Eigen::Index maxSamples() const override { return base_->maxSamples(); }
  /// The chosen clusters and levels (one cluster of every sample at level alpha for k = 1).
  MultiPlan plan(const Samples& samples, double alpha) const;

 private:
  GeneratorPtr base_;
  MultiOptions options_;
};

/// The distribution-free order-statistic rank for m calibration points: the smallest r with
/// P(Binomial(m, alpha) <= r - 1) >= 1 - delta. If the region scaled to the r-th smallest gauge
/// of m fresh exchangeable points, it covers at least alpha of their distribution with probability
/// at least 1 - delta (the covered share is Beta(r, m - r + 1)). Throws InvalidInput when no
/// r <= m will do (too few points for alpha and delta).
int toleranceRank(int m, double alpha, double delta);

/// Options of tolerance.
struct ToleranceOptions {
  double delta = 0.05;     ///< allowed probability of coverage below alpha; in (0, 1)
  std::uint64_t seed = 1;  ///< seed of the fit/calibration split
};

/// tolerance: a per-task, distribution-free tolerance region (docs/certificates.md). The visible
/// samples are split by a seeded shuffle: a third (at least 10) fits the shape (gauss's
/// principal-axes rectangle at alpha), the other two thirds' gauges about its centroid give the
/// scale, the toleranceRank-th smallest. Coverage >= alpha with probability >= 1 - delta for
/// exchangeable samples, needing no family truth; throws InvalidInput when the calibration part
/// is too small for alpha and delta (59 points for alpha 0.95 at delta 0.05, so about 89 samples).
class ToleranceGenerator final : public Generator {
 public:
  explicit ToleranceGenerator(ToleranceOptions options = {});
  ConvexPolygon generate(const Samples& samples, double alpha) const override;
  std::string_view name() const override { return "tolerance"; }
  Identity identity() const override;
  const ToleranceOptions& options() const { return options_; }

 private:
  ToleranceOptions options_;
};

}  // namespace obspace
