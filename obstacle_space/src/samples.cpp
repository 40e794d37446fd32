#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/samples.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>

namespace obspace {

void requireAlpha(double alpha) {
  if (!std::isfinite(alpha) || alpha <= 0.0 || alpha >= 1.0) {
    throw InvalidInput("alpha must lie strictly between 0 and 1, got " + std::to_string(alpha));
  }
}

Samples::Samples(PointMatrix points) : points_(std::move(points)) {
  const Eigen::Index n = points_.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(points_(i, 0)) || !std::isfinite(points_(i, 1))) {
      throw InvalidInput("sample " + std::to_string(i) + " has a NaN or infinite coordinate");
    }
    if (std::abs(points_(i, 0)) > kMaxCoordinate || std::abs(points_(i, 1)) > kMaxCoordinate) {
      throw InvalidInput("sample " + std::to_string(i) + " lies beyond 1e12 m of the origin");
    }
  }
  if (n < kMinCount) {
    throw InvalidInput("need at least " + std::to_string(kMinCount) + " samples, got " +
                       std::to_string(n));
  }
  const Eigen::Matrix2d cov = covariance();
  const double scale = cov.trace();
  if (!(scale > 0.0)) {
    throw InvalidInput("all " + std::to_string(n) + " samples are identical");
  }
  // Collinear: the smaller covariance eigenvalue vanishes relative to the larger one.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov, Eigen::EigenvaluesOnly);
  if (eig.eigenvalues()(0) <= 1e-12 * eig.eigenvalues()(1)) {
    throw InvalidInput("all samples lie on one line; a 2-D spread is needed");
  }
  // Spreads finer than the coordinates' floating-point resolution: fewer than 10^4 representable
  // steps across one standard deviation along the minor axis (sd 2.2e-6 m at 1e6 m from the
  // origin) leave every later step at rounding noise.
  const double magnitude = points_.cwiseAbs().maxCoeff();
  const double resolution = 1e4 * std::numeric_limits<double>::epsilon() * magnitude;
  if (!(std::sqrt(eig.eigenvalues()(0)) > resolution)) {
    std::ostringstream m;
    m << "the samples spread less than floating-point precision resolves at their distance from "
         "the origin (minor-axis sd "
      << std::sqrt(std::max(0.0, eig.eigenvalues()(0))) << " m at " << magnitude
      << " m; subtract an origin first)";
    throw InvalidInput(m.str());
  }
}

Point2 Samples::mean() const {
  return points_.colwise().mean().transpose();
}

Eigen::Matrix2d Samples::covariance() const {
  const Eigen::RowVector2d mu = points_.colwise().mean();
  const PointMatrix centered = points_.rowwise() - mu;
  return (centered.transpose() * centered) / static_cast<double>(points_.rows() - 1);
}

Samples Samples::transformed(const Eigen::Matrix2d& A, const Point2& b) const {
  if (!(std::abs(A.determinant()) > 0.0)) {
    throw InvalidInput("transform matrix is singular");
  }
  PointMatrix out = (points_ * A.transpose()).rowwise() + b.transpose();
  return Samples(std::move(out));
}

MinMaxNormalizer::MinMaxNormalizer(const Samples& samples) {
  lo_ = samples.points().colwise().minCoeff().transpose();
  span_ = samples.points().colwise().maxCoeff().transpose() - lo_;
}

PointMatrix MinMaxNormalizer::normalize(const PointMatrix& world) const {
  PointMatrix out(world.rows(), 2);
  out.col(0) = (world.col(0).array() - lo_.x()) / span_.x();
  out.col(1) = (world.col(1).array() - lo_.y()) / span_.y();
  return out;
}

PointMatrix MinMaxNormalizer::denormalize(const PointMatrix& normalized) const {
  PointMatrix out(normalized.rows(), 2);
  out.col(0) = normalized.col(0).array() * span_.x() + lo_.x();
  out.col(1) = normalized.col(1).array() * span_.y() + lo_.y();
  return out;
}

Point2 MinMaxNormalizer::normalize(const Point2& world) const {
  return (world - lo_).cwiseQuotient(span_);
}

Point2 MinMaxNormalizer::denormalize(const Point2& normalized) const {
  return normalized.cwiseProduct(span_) + lo_;
}

}  // namespace obspace
