#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/frame.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Eigenvalues>

namespace obspace {
namespace {

double frac(double x) {
  return x - std::floor(x);
}

}  // namespace

Frame::Frame(double theta, double skew) : theta_(theta), skew_(skew) {
  if (!std::isfinite(theta) || !std::isfinite(skew) || skew <= 0.0 || skew >= std::numbers::pi) {
    throw InvalidInput("frame skew must lie strictly between 0 and pi");
  }
  basis_ << std::cos(theta), std::cos(theta + skew), std::sin(theta), std::sin(theta + skew);
  inverse_ = basis_.inverse();
}

Frame Frame::principalAxes(const Samples& samples) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(samples.covariance());
  const Eigen::Vector2d major = eig.eigenvectors().col(1);
  double theta = std::atan2(major.y(), major.x());
  if (theta < 0.0)
    theta += std::numbers::pi;  // a direction, not an orientation: keep it in [0, pi)
  if (theta >= std::numbers::pi)
    theta -= std::numbers::pi;
  return Frame(theta, kHalfPi);
}

PointMatrix Frame::toFrame(const PointMatrix& world) const {
  return world * inverse_.transpose();
}

std::vector<Frame> frameFamily(double base_theta, int count) {
  if (count < 1)
    throw InvalidInput("frame count must be at least 1");
  // R2 sequence (Roberts 2018): a1 = 1/g, a2 = 1/g^2 with g the plastic number.
  constexpr double g = 1.32471795724474602596;
  const double a1 = 1.0 / g;
  const double a2 = 1.0 / (g * g);
  std::vector<Frame> frames;
  frames.reserve(static_cast<std::size_t>(count));
  frames.emplace_back(base_theta, Frame::kHalfPi);
  for (int k = 1; k < count; ++k) {
    const double theta = base_theta + std::numbers::pi * frac(0.5 + k * a1);
    const double skew = std::numbers::pi / 4.0 + std::numbers::pi / 4.0 * frac(0.5 + k * a2);
    frames.emplace_back(theta, skew);
  }
  return frames;
}

std::vector<Frame> randomFrames(int count, std::uint64_t seed) {
  if (count < 1)
    throw InvalidInput("frame count must be at least 1");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Frame> frames;
  frames.reserve(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double theta = std::numbers::pi * unit(rng);
    const double skew = std::numbers::pi / 4.0 + std::numbers::pi / 4.0 * unit(rng);
    frames.emplace_back(theta, skew);
  }
  return frames;
}

}  // namespace obspace
