#pragma once
/// \file
/// The paper's evaluation protocol: coverage of each method's obstacle spaces measured on
/// independent truth samples, aggregated per (method, samples, alpha).

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/runtime.hpp>
#include <obspace/scenarios/family.hpp>

namespace obspace::scenarios {

/// One column of an evaluation: a registered generator, its options, fed `samples` visible
/// samples per task.
struct MethodSpec {
  std::string method;
  Eigen::Index samples = 100;
  MethodOptions options;  ///< read by the method's factory (unread options are refused)
  std::string label() const { return method + ":" + std::to_string(samples); }
};

/// The generator of a method spec on a family, made by the registry: its options, with the
/// family and protocol offered as context (nn takes them to pick or check its model).
GeneratorPtr makeMethod(const GeneratorRegistry& registry, const MethodSpec& method,
                        const std::string& family, const std::string& protocol);

/// Parses "bb:100,ilp:2000"; throws InvalidInput on a malformed entry, a count below
/// Samples::kMinCount or a method the registry does not know.
std::vector<MethodSpec> parseMethodList(std::string_view list, const GeneratorRegistry& registry);

/// How a certificate's scale is taken from its K calibration scores (docs/certificates.md):
///  - conditional (training-conditional, the default): with probability >= 1 - confidence_delta
///    over the calibration draw, this certificate's scaled space holds for a fresh obstacle with
///    probability >= 1 - delta;
///  - marginal: the classic split-conformal rank: the probability >= 1 - delta holds on average
///    over calibration draws, not for each certificate.
enum class CertificateRule { kConditional, kMarginal };

/// paper: one instance, every task a fresh draw from it. family: tasks spread over many instances.
enum class Protocol { kPaper, kFamily };

/// Parses "paper" or "family".
Protocol parseProtocol(std::string_view name);
/// "paper" or "family".
std::string protocolName(Protocol protocol);

/// Settings of one evaluation run (defaults: docs/results.md).
struct EvaluationConfig {
  std::string family;
  Protocol protocol = Protocol::kPaper;
  std::vector<MethodSpec> methods;
  std::vector<double> alphas{0.8, 0.85, 0.9, 0.95, 0.99};
  int tasks = 1000;                    ///< per alpha
  Eigen::Index truth = 100000;         ///< truth samples per instance
  std::uint64_t seed = 1;              ///< task draws (and family-protocol instances)
  std::uint64_t instance_seed = 2026;  ///< the paper protocol's instance
  int instances = 50;                  ///< family protocol: instances the tasks spread over
  Eigen::Index pool = 0;               ///< visible-sample pool per instance; 0: automatic
  int threads = 0;                     ///< 0: all cores
  /// Processes the tasks spread over (cluster.hpp; default: this one). Only process 0 gets the
  /// rows: the others return a result without rows.
  Sharding sharding{};
  /// The program's generators and worker-thread start (runtime.hpp; default: the classical ones).
  Runtime runtime{};
  /// > 0: compare at equal correctness. Before the evaluation every method gets, per alpha, the
  /// scale about each polygon's centroid that puts this share of calibration tasks above alpha;
  /// calibration tasks come from their own instances ("evaluate/calibration-instance") or, under
  /// the paper protocol, their own draws of the instance: never the evaluated ones.
  double calibrate = 0.0;
  /// Family protocol: calibration instances (0: 20 for calibrate, defaultCalibration() for
  /// certify).
  int calibration_instances = 0;
  int calibration_tasks = 100;  ///< per alpha (calibrate; certify under the paper protocol)
  /// > 0: compare at certified correctness with this delta (docs/certificates.md): every method
  /// is certified per alpha on its own calibration tasks (family protocol: one task on each of
  /// calibration_instances fresh instances; paper protocol: calibration_tasks draws of the
  /// instance) with certify_rule, then evaluated. Excludes calibrate.
  double certify = 0.0;
  /// With certify: the training-conditional rule (default) at certify_confidence, or marginal.
  CertificateRule certify_rule = CertificateRule::kConditional;
  double certify_confidence = 0.05;
  /// Certificate files (obspace certify) to apply instead of calibrating: each must be for this
  /// family, the identity of one of the listed methods (options and model included) and its
  /// sample count, every alpha, and the family's sampling time; that method's rows use its
  /// scales and are reported certified with its delta. Family protocol only.
  std::vector<std::string> certificates;
  /// Adds the oracle references (obstacle_space/oracle.hpp; docs/results.md, "The oracle"):
  /// rows "oracle" and "multi-oracle", fitted to each instance's truth at each alpha, marked
  /// reference and never scaled or certified; every row gets its per-task area over each
  /// oracle's (mean and median); and, for each sample count, the Gaussian reference
  /// (gaussianReference) at the run's certification settings.
  bool oracle = false;
};

/// Throws InvalidInput unless the configuration is usable (family known, methods valid,
/// alphas in (0, 1), tasks >= 1, truth and pool large enough).
void validate(const EvaluationConfig& config);

/// The visible-sample pool size the configuration uses (config.pool, or the automatic size).
Eigen::Index poolSize(const EvaluationConfig& config);

/// The seed of the family-protocol evaluation instance k (tagged "evaluate/instance"; training
/// draws its instances from another tag, so the two never meet whatever seeds they are given).
std::uint64_t evaluationInstanceSeed(std::uint64_t seed, int k);

/// Aggregates over tasks for one (method, samples, alpha).
struct EvaluationRow {
  std::string method;
  Eigen::Index samples = 0;
  double alpha = 0.0;
  double mae_pp = 0.0;        ///< mean |coverage - alpha|, percentage points
  double rmse_pp = 0.0;       ///< root mean square of coverage - alpha, percentage points
  double mse = 0.0;           ///< mean (coverage - alpha)^2, coverage as a fraction
  double min_coverage = 0.0;  ///< fraction
  double max_coverage = 0.0;  ///< fraction
  double correctness = 0.0;   ///< share of tasks with coverage > alpha
  double mean_area = 0.0;     ///< m^2
  double mean_ms = 0.0;       ///< generation time per polygon
  int tasks = 0;
  double scale = 1.0;           ///< calibration scale applied (1 without calibration)
  bool certified = false;       ///< scale from a split-conformal certificate
  double delta = 0.0;           ///< the certificate's delta (certified rows)
  double correctness_lo = 0.0;  ///< 95% Wilson interval of the correctness
  double correctness_hi = 1.0;
  /// 95% interval of the correctness with the tasks clustered by instance (tasks on one instance
  /// are correlated: mean of the per-instance rates +- 1.96 of its standard error, clamped to
  /// [0, 1]); wider than Wilson's when the rate varies between instances.
  double correctness_instance_lo = 0.0;
  double correctness_instance_hi = 1.0;
  /// Certified rows: the measured correctness is consistent with the guarantee (the 95% interval
  /// of the correctness, instance-clustered when there are several instances, reaches
  /// 1 - delta). About 2.5% of rows whose guarantee holds are flagged inconsistent by chance.
  bool consistent = true;
  Identity identity;       ///< of the method's generator
  bool reference = false;  ///< an oracle row: fitted to the truth, not a method
  /// With EvaluationConfig::oracle: the mean and median over tasks of the row's area over the
  /// oracle's (single-part) and the multi-part oracle's for the task's instance and alpha (NaN
  /// without).
  double oracle_ratio_mean = std::numeric_limits<double>::quiet_NaN();
  double oracle_ratio_median = std::numeric_limits<double>::quiet_NaN();
  double multi_oracle_ratio_mean = std::numeric_limits<double>::quiet_NaN();
  double multi_oracle_ratio_median = std::numeric_limits<double>::quiet_NaN();
  /// Oracle rows: the mean over tasks of the KDE's alpha highest-density region's hull (before
  /// scaling) over the oracle's area: how much the KDE's smoothing widens the truth.
  double kde_inflation = std::numeric_limits<double>::quiet_NaN();
};

/// What estimation noise alone costs a certified Gaussian region (docs/results.md, "The gap"):
/// for an exactly Gaussian obstacle, the chi-square ellipse of the mean and covariance of
/// `samples` samples, certified like the run's methods (K calibration draws, rule, delta,
/// confidence), has mean area `certified` times the true alpha ellipse's (the smallest convex
/// region holding alpha), and `uncertified` without the certificate's scale. The same for every
/// Gaussian shape (the ellipse is affine-equivariant). Monte Carlo: `repeats` calibration draws,
/// each with its own test draws.
struct GaussianReference {
  Eigen::Index samples = 0;
  double alpha = 0.0;
  double certified = 0.0;
  double uncertified = 0.0;
  int repeats = 0;
};

struct EvaluationResult {
  std::vector<EvaluationRow> rows;  ///< methods outer, alphas inner
  int calibration_instances = 0;    ///< used (calibrate or certify; family protocol)
  double wall_s = 0.0;              ///< whole run
  double sampling_s = 0.0;          ///< drawing truth and pools
  int instances = 0;
  /// With oracle and certify: per sample count (outer) and alpha (inner).
  std::vector<GaussianReference> gaussian_references;
};

/// The Gaussian reference for `samples` samples at alpha, certified at delta with `rule`,
/// `confidence` and K = `calibration` draws, each draw's needed scale measured on `truth`
/// standard-normal points; `repeats` calibration draws of 200 test draws each, from seed.
GaussianReference gaussianReference(Eigen::Index samples, double alpha, double delta,
                                    CertificateRule rule, double confidence, int calibration,
                                    Eigen::Index truth, int repeats, std::uint64_t seed);

/// Progress messages for stderr (the library itself writes nowhere).
using ProgressFn = std::function<void(const std::string&)>;

/// Runs the evaluation on config.threads threads; deterministic for a configuration whatever
/// the thread count and the method list (every method sees the same instances and draws).
EvaluationResult evaluate(const EvaluationConfig& config, const ProgressFn& progress = {});

/// One task, for pictures: the instance, its truth, each method's visible samples and polygon.
struct TaskExample {
  InstancePtr instance;
  PointMatrix truth;
  std::vector<PointMatrix> visible;     ///< per method
  std::vector<ObstacleSpace> polygons;  ///< per method (all parts)
  std::vector<double> coverage;         ///< per method
};

/// Task 0 of the configuration at alpha, exactly as evaluate() draws it.
TaskExample exampleTask(const EvaluationConfig& config, double alpha);

}  // namespace obspace::scenarios
