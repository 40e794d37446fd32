#pragma once
/// \file
/// Position samples of an uncertain obstacle and their min-max normalisation.

#include <Eigen/Dense>

namespace obspace {

/// A 2-D point in the world frame [m].
using Point2 = Eigen::Vector2d;

/// n x 2 positions, one row per sample (x, y) [m]. Column-major, so the x values are contiguous,
/// then the y values: batched polygon tests stream both columns.
using PointMatrix = Eigen::Matrix<double, Eigen::Dynamic, 2>;

/// A validated set of position samples of one uncertain obstacle, world frame [m].
///
/// Invariants, checked once on construction (InvalidInput otherwise):
/// - at least kMinCount rows;
/// - every coordinate finite (no NaN, no infinity);
/// - not all identical and not all on one line: every generator estimates a 2-D spread (the
///   KDE bandwidth and the Gaussian fit use the sample covariance, which must be invertible).
class Samples {
 public:
  /// Fewest samples accepted. Ten is the least for which a 2 x 2 covariance, and so the KDE
  /// bandwidth, is estimated with some stability; the paper's networks see 100.
  static constexpr Eigen::Index kMinCount = 10;

  /// Largest coordinate accepted [m]: beyond it squared spreads lose all precision.
  static constexpr double kMaxCoordinate = 1e12;

  /// Validates and takes the points; throws InvalidInput naming the first offending row for a
  /// NaN, infinite or out-of-range coordinate, and refuses fewer than kMinCount points, identical
  /// or collinear points, and a spread below the floating-point resolution of the coordinates
  /// (minor-axis sd under 10^4 epsilon times the largest |coordinate|).
  explicit Samples(PointMatrix points);

  /// The positions, one row per sample [m].
  const PointMatrix& points() const { return points_; }
  /// Number of samples.
  Eigen::Index size() const { return points_.rows(); }
  /// Sample mean [m].
  Point2 mean() const;
  /// Unbiased sample covariance [m^2].
  Eigen::Matrix2d covariance() const;
  /// The samples mapped by p -> A p + b (A invertible); throws InvalidInput if A is singular.
  Samples transformed(const Eigen::Matrix2d& A, const Point2& b) const;

 private:
  PointMatrix points_;
};

/// Per-axis min-max scaling x' = (x - min(x)) / (max(x) - min(x)) (paper, Sec. "Input
/// normalization"), fitted on one sample set and applicable to any point, with its inverse.
class MinMaxNormalizer {
 public:
  /// Fits the per-axis minimum and range of the samples (both ranges are > 0 by Samples'
  /// invariant).
  explicit MinMaxNormalizer(const Samples& samples);

  /// World [m] -> normalised (the fitted samples land in [0, 1]^2).
  PointMatrix normalize(const PointMatrix& world) const;
  /// Normalised -> world [m]; exact inverse of normalize.
  PointMatrix denormalize(const PointMatrix& normalized) const;
  Point2 normalize(const Point2& world) const;
  Point2 denormalize(const Point2& normalized) const;

  /// Per-axis minimum [m].
  const Point2& lo() const { return lo_; }
  /// Per-axis range max - min [m], > 0.
  const Point2& span() const { return span_; }

 private:
  Point2 lo_;
  Point2 span_;
};

}  // namespace obspace
