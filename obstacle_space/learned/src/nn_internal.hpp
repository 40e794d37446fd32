#pragma once
// Internal: the LibTorch network and what training and inference share. Only nn_model.cpp and
// nn_train.cpp include this (and with it <torch/torch.h>).

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <obspace/learned/nn.hpp>

namespace obspace::detail {

/// alpha token + embedded points -> encoder -> 2-layer head on the alpha token -> 8 numbers in
/// min-max-normalised coordinates (paper Sec. "Neural networks architecture"). No positional
/// encoding: the input is a set.
struct NetImpl : torch::nn::Module {
  explicit NetImpl(const NnConfig& c);
  /// points: (B, N, 2) normalised; alpha: (B, 1). Returns (B, 8).
  torch::Tensor forward(const torch::Tensor& points, const torch::Tensor& alpha);

  torch::nn::Linear point_embed{nullptr}, alpha_embed{nullptr};
  torch::nn::TransformerEncoder encoder{nullptr};
  torch::nn::Linear head1{nullptr}, head2{nullptr};
};
TORCH_MODULE(Net);

/// The alpha feature fed to the alpha embedding: (alpha - 0.9) / 0.1, order 1 over 0.8..0.99.
inline double alphaFeature(double alpha) {
  return (alpha - 0.9) / 0.1;
}

/// Inputs of equal size stacked: normalised points (B, N, 2) with each set's min and range.
struct Batch {
  torch::Tensor points, alpha;
  std::vector<Point2> lo, span;
};
/// With `fixed` given, every set is normalised with that one min and range (a model of one known
/// obstacle), else each with its own.
struct Normalizer {
  Point2 lo, span;
};
Batch makeBatch(const std::vector<const PointMatrix*>& sets, const std::vector<double>& alphas,
                const std::optional<Normalizer>& fixed);

/// Denormalises one output row and makes it a valid convex polygon: the 4 vertices if they are
/// strictly convex and counter-clockwise, else their convex hull; *repaired counts the latter.
ConvexPolygon outputPolygon(const float* row, const Point2& lo, const Point2& span, int* repaired);

inline ConvexPolygon scaled(const ConvexPolygon& p, double s) {
  return p.scaled(s);
}

struct ModelState {
  NnConfig config;
  std::string family, protocol, manifest = "{}";
  std::vector<double> alphas, scales;
  std::optional<Normalizer> fixed;  ///< normalisation: fixed (known obstacle) or per set
};

}  // namespace obspace::detail

namespace obspace {

struct NnModel::Impl {
  detail::ModelState state;
  detail::Net net{nullptr};
  mutable std::mutex mutex;  // LibTorch modules are not documented as safe for concurrent calls
};

}  // namespace obspace
