#pragma once
/// \file
/// Gaussian mixtures with full covariances: EM fitting and Gaussian Mixture Regression.

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include <obspace/obstacle_space/samples.hpp>

namespace obspace::scenarios {

/// A mixture of d-dimensional Gaussians. Invariants: weights positive, summing to 1; covariances
/// symmetric positive definite.
struct GaussianMixture {
  std::vector<double> weights;
  std::vector<Eigen::VectorXd> means;
  std::vector<Eigen::MatrixXd> covariances;

  std::size_t size() const { return weights.size(); }
  int dim() const { return means.empty() ? 0 : static_cast<int>(means.front().size()); }
  /// Mean log-likelihood per row of data (n x d).
  double logLikelihood(const Eigen::MatrixXd& data) const;
};

/// Options of the EM fit.
struct EmOptions {
  int components = 4;  ///< K
  int max_iterations = 200;
  double tolerance = 1e-6;       ///< stop when the mean log-likelihood improves by less
  double regularization = 1e-6;  ///< added to each covariance diagonal, times the data variance
  std::uint64_t seed = 1;        ///< k-means++ initialisation
};

/// Fits a K-component full-covariance mixture to the rows of data by EM (k-means++ start);
/// deterministic for a seed. Throws InvalidInput if data has fewer rows than K or non-finite
/// values.
GaussianMixture fitGmm(const Eigen::MatrixXd& data, const EmOptions& options);

/// Gaussian Mixture Regression: the mixture of the joint model conditioned on its first
/// `input_dims` coordinates equal to `input`; the result is over the remaining coordinates.
/// Weights are the components' responsibilities for the input, means and covariances the
/// Gaussian conditionals.
GaussianMixture condition(const GaussianMixture& joint, const Eigen::VectorXd& input);

/// n samples of a 2-D mixture [m].
PointMatrix sampleMixture2d(const GaussianMixture& mixture, Eigen::Index n, std::mt19937_64& rng);

}  // namespace obspace::scenarios
