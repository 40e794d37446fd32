#pragma once
/// \file
/// Split-conformal certificates of obstacle spaces (docs/certificates.md): for a method, a sample
/// count and a family, a scale about each space's centroid such that, for a fresh obstacle of the
/// family and a fresh visible set, the scaled space holds at least alpha of the obstacle's
/// position distribution with probability at least 1 - delta.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/scenarios/evaluation.hpp>

namespace obspace::scenarios {

/// The split-conformal rank k = ceil((K + 1)(1 - delta)), 1-based, of K calibration scores:
/// with exchangeable scores, a new score is at most the k-th smallest with probability at least
/// k / (K + 1) >= 1 - delta. Throws InvalidInput if k > K (K too small for delta: K must be at
/// least ceil(1 / delta) - 1) or delta is not in (0, 1).
std::size_t conformalRank(std::size_t calibration_tasks, double delta);

/// The training-conditional rank: the smallest k with P(Binomial(K, 1 - delta) <= k - 1) >=
/// 1 - confidence_delta. With probability at least 1 - confidence_delta over the calibration
/// draw, a new score is at most the k-th smallest with probability at least 1 - delta (the share
/// below it is Beta(k, K + 1 - k)). Stricter than conformalRank (K = 100, 0.05 / 0.05: 99, not 96).
std::size_t conditionalRank(std::size_t calibration_tasks, double delta, double confidence_delta);

/// The rank a certificate uses: conformalRank(K, delta) when confidence_delta is 0, else
/// conditionalRank(K, delta, confidence_delta). Throws like them (bad delta, K too small).
std::size_t certificateRank(std::size_t calibration_tasks, double delta, double confidence_delta);

/// The certificateRank-th smallest (1-based) of the scores.
double conformalQuantile(std::vector<double> scores, double delta, double confidence_delta = 0.0);

/// 95% Wilson score interval of a share of successes k out of n.
struct Interval {
  double lo = 0.0, hi = 1.0;
};
Interval wilson95(std::uint64_t k, std::uint64_t n);

/// What to certify (defaults: docs/certificates.md).
struct CertifyConfig {
  std::string family;
  MethodSpec method;  ///< generator and visible samples per task
  std::vector<double> alphas{0.8, 0.9, 0.95};
  double delta = 0.05;  ///< allowed probability of coverage below alpha
  /// 0: the marginal split-conformal rule; > 0: the training-conditional rule, holding for the
  /// calibration set at hand with probability 1 - confidence_delta.
  double confidence_delta = 0.0;
  int calibration_instances = 100;  ///< K: one task on each fresh instance
  Eigen::Index truth = 20000;       ///< truth samples per calibration instance
  std::uint64_t seed = 1;           ///< streams "certify/..." (never evaluate's)
  int threads = 0;                  ///< 0: all cores
  GeneratorConfig generators{};
  /// Processes the calibration instances spread over (cluster.hpp); every process gets the
  /// certificate, process 0 writes it.
  Sharding sharding{};
};

/// A certificate: per alpha, the scale about the centroid to apply to the method's spaces.
struct Certificate {
  std::string method, family;
  Eigen::Index samples = 0;
  std::vector<double> alphas, scales;
  double delta = 0.05;
  double confidence_delta = 0.0;  ///< 0: marginal rule
  int calibration_instances = 0;
  Eigen::Index truth = 0;
  std::uint64_t seed = 0;
  std::string version;  ///< obspace version that made it
  /// The certified scale at alpha (one of the certified alphas); throws InvalidInput otherwise.
  double scaleAt(double alpha) const;
  /// Throws InvalidInput unless the certificate is for this method and sample count.
  void requireFor(const std::string& method, Eigen::Index samples) const;
  /// Throws InvalidInput unless the certificate is for this family.
  void requireFamily(const std::string& family) const;
};

/// Needed scale of one task: the smallest scale about the centroid at which the space covers more
/// than alpha of the truth samples (infinity when even 50x does not).
double neededScale(const ObstacleSpace& space, const PointMatrix& truth, double alpha);

/// Calibrates: K tasks, task k on the fresh instance of seed streamSeed("certify/instance", seed,
/// k) with its own visible draw and truth; the scale per alpha is the conformal quantile of the
/// needed scales. Deterministic whatever the thread count. Throws InvalidInput for a bad
/// configuration or when the quantile is infinite (the method cannot be certified).
Certificate certify(const CertifyConfig& config, const ProgressFn& progress = {});

/// JSON with the guarantee and its assumption spelt out; load checks every field.
std::string certificateJson(const Certificate& certificate);
void saveCertificate(const std::filesystem::path& path, const Certificate& certificate);
Certificate loadCertificate(const std::filesystem::path& path);

}  // namespace obspace::scenarios
