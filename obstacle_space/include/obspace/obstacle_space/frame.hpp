#pragma once
/// \file
/// Linear frames: the two edge directions of a parallelogram obstacle space.

#include <cstdint>
#include <vector>

#include <obspace/obstacle_space/samples.hpp>

namespace obspace {

/// A linear frame of the plane: two unit edge directions u and v in the world frame.
///
/// Frame coordinates q of a world point p solve p = q0 u + q1 v, so an axis-aligned box in frame
/// coordinates is a parallelogram in the world with edges along u and v. Invariant: the angle
/// from u to v lies in (0, pi), so the basis is right-handed (det > 0) and boxes map to
/// counter-clockwise parallelograms.
class Frame {
 public:
  /// The world axes: u = x, v = y (boxes are axis-aligned rectangles).
  static Frame axisAligned() { return Frame(0.0, kHalfPi); }
  /// u at angle theta [rad] from the x axis, v at theta + skew; skew in (0, pi).
  Frame(double theta, double skew);
  /// The rectangle frame of the samples' principal axes (u along the major axis).
  static Frame principalAxes(const Samples& samples);

  /// Columns u and v.
  const Eigen::Matrix2d& basis() const { return basis_; }
  /// Angle of u from the x axis [rad].
  double theta() const { return theta_; }
  /// Angle from u to v [rad], in (0, pi).
  double skew() const { return skew_; }
  /// World area of a unit box in frame coordinates: |det basis| = sin(skew).
  double areaScale() const { return basis_.determinant(); }
  /// World -> frame coordinates, row by row.
  PointMatrix toFrame(const PointMatrix& world) const;
  /// Frame -> world coordinates of one point.
  Point2 toWorld(const Point2& q) const { return basis_ * q; }

  static constexpr double kHalfPi = 1.57079632679489661923;

 private:
  double theta_;
  double skew_;
  Eigen::Matrix2d basis_;
  Eigen::Matrix2d inverse_;
};

/// The documented frame family searched by ilp (frame search), optimal and the expert
/// (docs/method.md): frame 0 is the principal-axes rectangle at base_theta; frame k > 0 takes
/// its rotation and skew from the k-th point of the R2 low-discrepancy sequence,
/// theta = base_theta + pi * frac(k a1), skew = 45 deg + 45 deg * frac(k a2), which covers
/// rotations [0, pi) x skews [45, 90] deg evenly for any count. Skews above 90 deg are not needed:
/// the parallelogram with edges (theta, theta + s) is the one with edges (theta + s, theta + pi).
std::vector<Frame> frameFamily(double base_theta, int count);

/// count frames with rotation uniform in [0, pi) and skew uniform in [45, 90] deg, drawn from
/// seed; the same seed gives the same frames.
std::vector<Frame> randomFrames(int count, std::uint64_t seed);

}  // namespace obspace
