#pragma once
/// \file
/// Split-conformal certificates of obstacle spaces (docs/certificates.md): for one generator (its
/// identity), a sample count, a family and lead times, a scale about each space's centroid such
/// that the scaled space of a fresh obstacle holds at least alpha of the obstacle's position
/// distribution with probability at least 1 - delta.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/scenarios/evaluation.hpp>

namespace obspace::scenarios {

/// "conditional" or "marginal".
std::string ruleName(CertificateRule rule);
/// Parses "conditional" or "marginal"; throws InvalidInput naming both.
CertificateRule parseRule(std::string_view name);

/// The split-conformal rank k = ceil((K + 1)(1 - delta)), 1-based, of K calibration scores:
/// with exchangeable scores, a new score is at most the k-th smallest with probability at least
/// k / (K + 1) >= 1 - delta. Throws InvalidInput if k > K or delta is not in (0, 1).
std::size_t conformalRank(std::size_t calibration_tasks, double delta);

/// The training-conditional rank: the smallest k with P(Binomial(K, 1 - delta) <= k - 1) >=
/// 1 - confidence_delta. With probability at least 1 - confidence_delta over the calibration
/// draw, a new score is at most the k-th smallest with probability at least 1 - delta (the share
/// below it is Beta(k, K + 1 - k)). Stricter than conformalRank (K = 100, 0.05 / 0.05: 99, not 96).
std::size_t conditionalRank(std::size_t calibration_tasks, double delta, double confidence_delta);

/// The fewest calibration tasks for which the rule's rank exists at delta (and confidence_delta):
/// marginal ceil(1 / delta) - 1, conditional ceil(ln(confidence_delta) / ln(1 - delta)).
std::size_t minimumCalibration(CertificateRule rule, double delta, double confidence_delta);

/// The calibration tasks used when none is given: max(100, minimumCalibration(...)).
int defaultCalibration(CertificateRule rule, double delta, double confidence_delta);

/// The rank the rule uses; throws InvalidInput for a bad delta or confidence delta, or, when K is
/// below minimumCalibration, with that minimum in the message.
std::size_t certificateRank(std::size_t calibration_tasks, CertificateRule rule, double delta,
                            double confidence_delta);

/// The certificateRank-th smallest (1-based) of the scores.
double certifiedQuantile(std::vector<double> scores, CertificateRule rule, double delta,
                         double confidence_delta);

/// 95% Wilson score interval of a share of successes k out of n.
struct Interval {
  double lo = 0.0, hi = 1.0;
};
Interval wilson95(std::uint64_t k, std::uint64_t n);

/// What to certify (defaults: docs/certificates.md).
struct CertifyConfig {
  std::string family;
  MethodSpec method;  ///< generator, its options and visible samples per task
  std::vector<double> alphas{0.8, 0.9, 0.95};
  double delta = 0.05;  ///< allowed probability of coverage below alpha
  CertificateRule rule = CertificateRule::kConditional;
  double confidence_delta = 0.05;  ///< conditional rule: the calibration draw's failure chance
  int calibration_instances = 0;   ///< K, one task on each fresh instance (0: defaultCalibration)
  Eigen::Index truth = 20000;      ///< truth samples per calibration instance and lead time
  /// Lead times [s] to certify (the instance's time the samples describe, sampleAt); each gets its
  /// own scales. Empty: the family's own sampling time (Instance::sample). Static families have
  /// no lead time (a certificate covers every time) and refuse a list.
  std::vector<double> lead_times;
  std::uint64_t seed = 1;  ///< streams "certify/..." (never evaluate's)
  int threads = 0;         ///< 0: all cores
  /// Processes the calibration instances spread over (cluster.hpp); every process gets the
  /// certificate, process 0 writes it.
  Sharding sharding{};
  /// The program's generators and worker-thread start (runtime.hpp; default: the classical ones).
  Runtime runtime{};
};

/// A certificate: per lead time and alpha, the scale about the centroid to apply to the spaces of
/// exactly one generator (its identity) at one sample count on one family.
struct Certificate {
  Identity identity;  ///< of the generator it was made for
  std::string family;
  Eigen::Index samples = 0;
  std::vector<double> alphas;
  bool family_moves = false;       ///< the family's obstacles move (lead times matter)
  std::vector<double> lead_times;  ///< [s]; empty: the family's sampling time (or any: static)
  std::vector<std::vector<double>> scales;  ///< [lead time][alpha]; one row without lead times
  CertificateRule rule = CertificateRule::kConditional;
  double delta = 0.05;
  double confidence_delta = 0.05;  ///< conditional rule
  int calibration_instances = 0;
  Eigen::Index truth = 0;
  std::uint64_t seed = 0;
  std::string version;     ///< obspace version that made it
  std::string provenance;  ///< JSON object: version, revision, command, seeds, generator
  std::string source;      ///< the file it was read from ("" if made in memory), for messages

  std::string method() const { return identity.method(); }
  /// "nn:100".
  std::string label() const { return method() + ":" + std::to_string(samples); }
  /// Where the certificate is from, for messages ("FILE: " or "").
  std::string where() const { return source.empty() ? "" : source + ": "; }
  /// The scale at alpha for spaces drawn at the family's sampling time (every time for a static
  /// family); throws InvalidInput for an uncovered alpha or when the certificate covers lead
  /// times only.
  double scaleAt(double alpha) const;
  /// The scale at alpha for spaces of the obstacle's distribution at lead time t [s] (static
  /// families: any t); throws InvalidInput when t or alpha is not covered.
  double scaleAt(double alpha, double lead_time) const;
  /// True if spaces at lead time t may use the certificate.
  bool coversLeadTime(double lead_time) const;
  /// "the family's sampling time", "every time (static family)" or "3, 5.5, ... s".
  std::string leadTimesText() const;
  /// The scale for a space that `generator` made from `samples` samples at alpha, of an obstacle
  /// of `family` ("": not named) whose samples describe `lead_time` (none: not given): refused
  /// (InvalidInput, one line) unless the certificate is for exactly that generator identity,
  /// sample count, family, alpha and lead time (a static family's certificate takes no lead time;
  /// a moving family's with lead times needs one). `lead_time_option` is how the caller's user
  /// gives the lead time ("--lead-time", "lead_time"), for the messages.
  double scaleFor(const Identity& generator, Eigen::Index samples, double alpha,
                  std::optional<double> lead_time, const std::string& family,
                  const std::string& lead_time_option) const;
  /// Throws InvalidInput, one line naming the file and the first key that differs, unless the
  /// certificate is for this generator identity and sample count.
  void requireFor(const Identity& generator, Eigen::Index samples) const;
  /// Throws InvalidInput unless the certificate is for this family.
  void requireFamily(const std::string& family) const;
};

/// Needed scale of one task: the smallest scale about the centroid at which the space covers more
/// than alpha of the truth samples (infinity when even 50x does not).
double neededScale(const ObstacleSpace& space, const PointMatrix& truth, double alpha);

/// Calibrates: K tasks, task k on the fresh instance of seed streamSeed("certify/instance", seed,
/// k) with its own visible draws and truth (per lead time); the scale per lead time and alpha is
/// the certified quantile of the needed scales. Deterministic whatever the thread count. Throws
/// InvalidInput for a bad configuration or when the quantile is infinite.
Certificate certify(const CertifyConfig& config, const ProgressFn& progress = {});

/// JSON with the guarantee, its assumptions, the generator's identity and the provenance;
/// loadCertificate checks every field and refuses files without an identity (older versions).
std::string certificateJson(const Certificate& certificate);
void saveCertificate(const std::filesystem::path& path, const Certificate& certificate);
Certificate loadCertificate(const std::filesystem::path& path);

/// The one sentence a planner can quote for this certificate (also its JSON's "guarantee").
std::string guaranteeSentence(const Certificate& certificate);

}  // namespace obspace::scenarios
