#pragma once
/// \file
/// Kernel density estimate of sample positions, binned on a grid laid in a frame, via FFT.

#include <cstddef>
#include <memory>

#include <obspace/obstacle_space/frame.hpp>
#include <obspace/obstacle_space/polygon.hpp>
#include <obspace/obstacle_space/samples.hpp>

namespace obspace {

/// Rule giving the bandwidth factor h of the Gaussian kernel H = (scale h)^2 Sigma.
/// In two dimensions Scott's n^(-1/(d+4)) and Silverman's (4/(d+2))^(1/(d+4)) n^(-1/(d+4)) are
/// the same number, n^(-1/6); both names are accepted so configurations read as intended.
enum class BandwidthRule { kScott, kSilverman };

/// Options of the gridded KDE (defaults justified in docs/method.md).
struct KdeOptions {
  int grid_size = 128;  ///< cells along each frame axis; >= 16
  BandwidthRule rule = BandwidthRule::kScott;
  double bandwidth_scale = 1.0;  ///< factor on the rule's bandwidth; > 0
  double padding = 4.0;          ///< margin beyond the samples, in kernel std devs per axis; >= 3
};

class KdeGrid;

/// FFTW plans by transform size, made at first use and kept for the cache's lifetime (executing a
/// kept plan on fresh, equally aligned buffers is thread-safe). Whoever builds KDEs repeatedly
/// owns one: a GeneratorRegistry shares one with every generator it makes, a generator made
/// directly makes its own, and the plans are destroyed with the last owner. FFTW's planner is
/// process-wide and not thread-safe, so making and destroying a plan take one process-wide lock
/// inside; the plans themselves do not change results (FFTW_ESTIMATE: the same plan for a size).
/// Thread-safe.
class FftPlanCache {
 public:
  FftPlanCache();
  ~FftPlanCache();
  FftPlanCache(const FftPlanCache&) = delete;
  FftPlanCache& operator=(const FftPlanCache&) = delete;
  /// Transform sizes planned so far.
  std::size_t size() const;

  struct Impl;

 private:
  friend class KdeGrid;
  std::unique_ptr<Impl> impl_;
};

/// Throws InvalidInput unless the options are in range.
void validate(const KdeOptions& options);

/// The kernel covariance H [m^2] of the samples under the options: (scale * h)^2 * Sigma.
Eigen::Matrix2d bandwidthMatrix(const Samples& samples, const KdeOptions& options);

/// A Gaussian KDE of the samples, integrated over the cells of a regular grid in a frame.
///
/// Cell (i, j) spans [lo0 + i d0, lo0 + (i+1) d0) x [lo1 + j d1, lo1 + (j+1) d1) in frame
/// coordinates; i indexes the u axis, j the v axis. weight(i, j) is the KDE mass of the cell; the
/// weights sum to 1. Built by linear binning of the samples onto the cell centres, then a
/// convolution with the discretised kernel through FFTW (real-to-complex), zero-padded so it is
/// a linear, not circular, convolution.
class KdeGrid {
 public:
  /// Estimates the density of the samples on a grid in the frame, with the FFT plans of `plans`
  /// (null: plans made for this estimate and destroyed after it); thread-safe.
  KdeGrid(const Samples& samples, const Frame& frame, const KdeOptions& options = {},
          const FftPlanCache* plans = nullptr);

  /// Cells along u and along v.
  int size() const { return n_; }
  /// Mass of cell (i, j), i along u, j along v; all >= 0, summing to 1.
  double weight(int i, int j) const { return weights_[static_cast<std::size_t>(i) * n_ + j]; }
  /// All masses, row i (u) major.
  const std::vector<double>& weights() const { return weights_; }
  /// The frame the grid is laid in.
  const Frame& frame() const { return frame_; }
  /// Frame coordinates of the grid's lower corner.
  const Point2& lo() const { return lo_; }
  /// Cell size along u and v in frame coordinates [m].
  const Point2& cell() const { return cell_; }
  /// World area of one cell [m^2].
  double cellArea() const { return cell_.x() * cell_.y() * frame_.areaScale(); }
  /// The world parallelogram covering cells i0..i1 x j0..j1 (inclusive).
  ConvexPolygon boxPolygon(int i0, int j0, int i1, int j1) const;
  /// World area [m^2] of the alpha highest-density region: the fewest cells, densest first,
  /// whose mass reaches alpha. No region with KDE mass alpha is smaller (up to the grid).
  double hdrArea(double alpha) const;
  /// Cell indices sorted by decreasing weight (ties by index, so the order is deterministic).
  std::vector<int> cellsByWeight() const;

 private:
  Frame frame_;
  int n_;
  Point2 lo_;
  Point2 cell_;
  std::vector<double> weights_;
};

}  // namespace obspace
