#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/files.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/obstacle_space/limits.hpp>
#include <obspace/obstacle_space/parallel.hpp>
#include <obspace/obstacle_space/version.hpp>
#include <obspace/scenarios/certify.hpp>
#include <obspace/scenarios/family.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

namespace obspace::scenarios {
namespace {

constexpr double kMaxScale = 50.0;

void validate(const CertifyConfig& c) {
  makeFamily(c.family);  // throws naming the known families
  if (c.method.samples < Samples::kMinCount)
    throw InvalidInput("certify: at least " + std::to_string(Samples::kMinCount) + " samples");
  if (c.alphas.empty())
    throw InvalidInput("certify: no alpha given");
  for (double a : c.alphas)
    requireAlpha(a);
  certificateRank(static_cast<std::size_t>(std::max(c.calibration_instances, 0)), c.delta,
                  c.confidence_delta);
  if (c.truth < 1000)
    throw InvalidInput("certify: at least 1000 truth samples per instance");
  // Each worker holds one instance's truth and visible samples and a zero-padded KDE grid.
  const double grid = 2.0 * c.generators.kde.grid_size;
  requireMemory(resolveThreads(c.threads) *
                    (16.0 * (static_cast<double>(c.truth) + static_cast<double>(c.method.samples)) +
                     48.0 * grid * grid),
                "certify (truth, samples, grid, threads)");
}

}  // namespace

std::size_t conformalRank(std::size_t calibration_tasks, double delta) {
  if (!(delta > 0.0 && delta < 1.0))
    throw InvalidInput("delta must be in (0, 1)");
  const double k = std::ceil((static_cast<double>(calibration_tasks) + 1.0) * (1.0 - delta) - 1e-9);
  if (k > static_cast<double>(calibration_tasks)) {
    const auto needed = static_cast<long>(std::ceil(1.0 / delta - 1e-9)) - 1;
    throw InvalidInput("delta " + std::to_string(delta) + " needs at least " +
                       std::to_string(needed) + " calibration tasks (have " +
                       std::to_string(calibration_tasks) + ")");
  }
  return static_cast<std::size_t>(std::max(1.0, k));
}

std::size_t conditionalRank(std::size_t calibration_tasks, double delta, double confidence_delta) {
  if (!(delta > 0.0 && delta < 1.0))
    throw InvalidInput("delta must be in (0, 1)");
  return static_cast<std::size_t>(
      toleranceRank(static_cast<int>(calibration_tasks), 1.0 - delta, confidence_delta));
}

std::size_t certificateRank(std::size_t calibration_tasks, double delta, double confidence_delta) {
  return confidence_delta > 0.0 ? conditionalRank(calibration_tasks, delta, confidence_delta)
                                : conformalRank(calibration_tasks, delta);
}

double conformalQuantile(std::vector<double> scores, double delta, double confidence_delta) {
  const std::size_t k = certificateRank(scores.size(), delta, confidence_delta);
  std::nth_element(scores.begin(), scores.begin() + static_cast<std::ptrdiff_t>(k - 1),
                   scores.end());
  return scores[k - 1];
}

Interval wilson95(std::uint64_t k, std::uint64_t n) {
  if (n == 0)
    return {};
  const double z = 1.959963984540054, nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double centre = p + z * z / (2.0 * nn);
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z * z / (4.0 * nn * nn));
  const double d = 1.0 + z * z / nn;
  return {std::max(0.0, (centre - half) / d), std::min(1.0, (centre + half) / d)};
}

double Certificate::scaleAt(double alpha) const {
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    if (std::abs(alphas[k] - alpha) < 1e-12)
      return scales[k];
  }
  std::ostringstream known;
  for (double a : alphas)
    known << (known.tellp() > 0 ? ", " : "") << a;
  throw InvalidInput("the certificate does not cover alpha " + std::to_string(alpha) +
                     " (certified: " + known.str() + ")");
}

void Certificate::requireFor(const std::string& m, Eigen::Index n) const {
  if (m != method || n != samples) {
    throw InvalidInput("the certificate is for " + method + ":" + std::to_string(samples) +
                       ", not " + m + ":" + std::to_string(n));
  }
}

void Certificate::requireFamily(const std::string& f) const {
  if (f != family)
    throw InvalidInput("the certificate is for family " + family + ", not " + f);
}

double neededScale(const ObstacleSpace& space, const PointMatrix& truth, double alpha) {
  if (space.scaled(kMaxScale).coverage(truth) <= alpha)
    return std::numeric_limits<double>::infinity();
  return coverageScale(space, truth, alpha, 1.0 / kMaxScale, kMaxScale);
}

Certificate certify(const CertifyConfig& config, const ProgressFn& progress) {
  validate(config);
  const FamilyPtr family = makeFamily(config.family);
  const GeneratorPtr generator = makeGenerator(config.method.method, config.generators);
  const int K = config.calibration_instances;
  const std::size_t na = config.alphas.size();
  // Job k: calibration instance k. Every process gets every needed scale.
  const std::vector<std::string> records = runSharded(
      K, resolveThreads(config.threads),
      [&](int k) {
        const std::uint64_t s =
            streamSeed("certify/instance", config.seed, static_cast<std::uint64_t>(k));
        const InstancePtr instance = family->instance(s);
        Rng truth_rng(streamSeed("certify/truth", s, config.seed));
        const PointMatrix truth = instance->sample(config.truth, truth_rng);
        Rng visible_rng(streamSeed("certify/visible", s, config.seed));
        const Samples visible(instance->sample(config.method.samples, visible_rng));
        std::vector<double> out(na);
        for (std::size_t a = 0; a < na; ++a) {
          const ObstacleSpace space = generator->generateSpace(visible, config.alphas[a]);
          out[a] = neededScale(space, truth, config.alphas[a]);
        }
        return RecordWriter().f64s(out).take();
      },
      config.sharding, "certify " + config.sharding.key, true);
  std::vector<double> need(static_cast<std::size_t>(K) * na);
  for (int k = 0; k < K; ++k) {
    RecordReader r(records[static_cast<std::size_t>(k)]);
    const std::vector<double> v = r.f64s();
    for (std::size_t a = 0; a < na; ++a)
      need[a * static_cast<std::size_t>(K) + static_cast<std::size_t>(k)] = v.at(a);
  }
  Certificate c;
  c.method = config.method.method;
  c.samples = config.method.samples;
  c.family = config.family;
  c.alphas = config.alphas;
  c.delta = config.delta;
  c.confidence_delta = config.confidence_delta;
  c.calibration_instances = K;
  c.truth = config.truth;
  c.seed = config.seed;
  c.version = kVersion;
  for (std::size_t a = 0; a < na; ++a) {
    const std::vector<double> v(need.begin() + static_cast<std::ptrdiff_t>(a * K),
                                need.begin() + static_cast<std::ptrdiff_t>((a + 1) * K));
    const double scale = conformalQuantile(v, config.delta, config.confidence_delta);
    if (!std::isfinite(scale)) {
      throw InvalidInput("certify: " + config.method.label() + " cannot be certified at alpha " +
                         std::to_string(config.alphas[a]) +
                         ": too many calibration tasks need more than a 50x scale");
    }
    c.scales.push_back(scale);
    if (progress)
      progress("certify: alpha " + std::to_string(config.alphas[a]) + ": scale " +
               std::to_string(scale));
  }
  return c;
}

std::string certificateJson(const Certificate& c) {
  std::ostringstream statement;
  statement << "For a fresh obstacle of family '" << c.family << "' and " << c.samples
            << " fresh visible samples of it, the " << c.method
            << " obstacle space scaled about its centroid by the scale of alpha holds at least "
               "alpha of the obstacle's position distribution with probability at least "
            << 1.0 - c.delta << " (delta " << c.delta << ")";
  if (c.confidence_delta > 0.0)
    statement << ", for this calibration with confidence " << 1.0 - c.confidence_delta;
  statement << ".";
  const nlohmann::json j{
      {"kind", "obspace certificate"},
      {"method", c.method},
      {"samples", c.samples},
      {"family", c.family},
      {"alphas", c.alphas},
      {"scales", c.scales},
      {"delta", c.delta},
      {"calibration_instances", c.calibration_instances},
      {"truth", c.truth},
      {"seed", c.seed},
      {"version", c.version},
      {"guarantee", statement.str()},
      {"assumption",
       "split conformal, finite sample: the calibration tasks (one per fresh instance from the "
       "family's generator, streams certify/*) and the new task are exchangeable; the coverage is "
       "measured on the instance's truth samples; the probability is over both the calibration "
       "draw and the new task (marginal, not per instance)"},
      {"confidence_delta", c.confidence_delta},
      {"rule",
       c.confidence_delta > 0.0
           ? "scale = k-th smallest needed scale of K tasks, k the smallest with "
             "P(Binomial(K, 1 - delta) <= k - 1) >= 1 - confidence_delta"
           : "scale = k-th smallest needed scale of K tasks, k = ceil((K + 1)(1 - delta))"}};
  return j.dump(2);
}

void saveCertificate(const std::filesystem::path& path, const Certificate& c) {
  writeFileAtomically(path.string(), certificateJson(c) + "\n");
}

Certificate loadCertificate(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InvalidInput(path.string() + ": cannot open the certificate (not a file)");
  std::ifstream in(path);
  if (!in)
    throw InvalidInput(path.string() + ": cannot open the certificate");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("kind") != "obspace certificate")
      throw InvalidInput(path.string() + ": not an obspace certificate");
    Certificate c;
    c.method = j.at("method").get<std::string>();
    c.samples = j.at("samples").get<Eigen::Index>();
    c.family = j.at("family").get<std::string>();
    c.alphas = j.at("alphas").get<std::vector<double>>();
    c.scales = j.at("scales").get<std::vector<double>>();
    c.delta = j.at("delta").get<double>();
    c.confidence_delta = j.value("confidence_delta", 0.0);
    c.calibration_instances = j.at("calibration_instances").get<int>();
    c.truth = j.at("truth").get<Eigen::Index>();
    c.seed = j.at("seed").get<std::uint64_t>();
    c.version = j.at("version").get<std::string>();
    if (c.alphas.empty() || c.alphas.size() != c.scales.size())
      throw InvalidInput(path.string() + ": one scale per alpha is needed");
    for (std::size_t k = 0; k < c.alphas.size(); ++k) {
      requireAlpha(c.alphas[k]);
      if (!(c.scales[k] > 0.0) || !std::isfinite(c.scales[k]))
        throw InvalidInput(path.string() + ": scales must be positive and finite");
    }
    certificateRank(static_cast<std::size_t>(std::max(c.calibration_instances, 0)), c.delta,
                    c.confidence_delta);
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(path.string() + ": corrupt certificate (" + e.what() + ")");
  }
}

}  // namespace obspace::scenarios
