#pragma once
// Internal: the LibTorch network and what training and inference share. Only nn_model.cpp and
// nn_train.cpp include this (and with it <torch/torch.h>).

#include <cmath>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <obspace/learned/nn.hpp>

#include "model_file.hpp"

namespace obspace::detail {

/// alpha token + embedded points -> encoder -> 2-layer head on the alpha token (paper Sec.
/// "Neural networks architecture"). No positional encoding: the input is a set. The alpha token
/// embeds the set's features (alpha; for whitened input also the anisotropy and the count).
struct NetImpl : torch::nn::Module {
  explicit NetImpl(const NnConfig& c);
  /// points: (B, N, 2) normalised; features: (B, featureCount). Returns (B, outputCount).
  torch::Tensor forward(const torch::Tensor& points, const torch::Tensor& features);

  torch::nn::Linear point_embed{nullptr}, alpha_embed{nullptr};
  torch::nn::TransformerEncoder encoder{nullptr};
  torch::nn::Linear head1{nullptr}, head2{nullptr};
};
TORCH_MODULE(Net);

inline bool whitened(const NnConfig& c) {
  return c.input == "whiten" || c.input == "whiten-scale";
}
/// whiten-scale: the set's absolute spread (log of its standard deviations in metres) is an
/// input too, so the network can use the family's prior on the size.
inline bool scaleFeatures(const NnConfig& c) {
  return c.input == "whiten-scale";
}
inline bool supportOutput(const NnConfig& c) {
  return c.output == "support";
}
inline int featureCount(const NnConfig& c) {
  return scaleFeatures(c) ? 5 : (whitened(c) ? 3 : 1);
}
inline int outputCount(const NnConfig& c) {
  return supportOutput(c) ? 2 + c.directions : 8;
}

/// The alpha feature fed to the alpha embedding: (alpha - 0.9) / 0.1, order 1 over 0.8..0.99.
inline double alphaFeature(double alpha) {
  return (alpha - 0.9) / 0.1;
}
/// Radius of a standard normal's alpha region, sqrt(-2 ln(1 - alpha)): the support output's
/// prior in whitened coordinates (the network starts as a Gaussian fit).
inline double gaussRadius(double alpha) {
  return std::sqrt(-2.0 * std::log(1.0 - alpha));
}

/// world = origin + A w: how a set's normalised coordinates w map back to the world.
struct SetFrame {
  Point2 origin = Point2::Zero();
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  Point2 toLocal(const Point2& x) const { return A.inverse() * (x - origin); }
};

/// Inputs of equal size stacked: normalised points (B, N, 2), features (B, F), each set's frame.
struct Batch {
  torch::Tensor points, features;
  std::vector<SetFrame> frames;
};
/// The frame of one set: min-max (fixed or its own), or whitened.
SetFrame setFrame(const PointMatrix& set, const NnConfig& c,
                  const std::optional<Normalizer>& fixed);
/// Appends each row of `points` in the frame's local coordinates, A^-1 (x - origin), as 2 floats
/// (the network's input of a whitened set, and the coverage loss's held-out samples).
void writeLocal(const PointMatrix& points, const SetFrame& f, float*& out);
Batch makeBatch(const std::vector<const PointMatrix*>& sets, const std::vector<double>& alphas,
                const NnConfig& c, const std::optional<Normalizer>& fixed);

/// Makes one output row a valid convex polygon in the world. Quad: the 4 vertices if strictly
/// convex and counter-clockwise, else their convex hull (*repaired counts those). Support: the
/// intersection of the K half-planes (never repaired).
ConvexPolygon outputPolygon(const float* row, const SetFrame& frame, const NnConfig& c,
                            double alpha, int* repaired);

inline ConvexPolygon scaled(const ConvexPolygon& p, double s) {
  return p.scaled(s);
}

}  // namespace obspace::detail

namespace obspace {

struct NnModel::Impl {
  detail::ModelState state;
  detail::Net net{nullptr};
  mutable std::mutex mutex;  // LibTorch modules are not documented as safe for concurrent calls
};

}  // namespace obspace
