#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/files.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/obstacle_space/jobs.hpp>
#include <obspace/obstacle_space/limits.hpp>
#include <obspace/obstacle_space/parallel.hpp>
#include <obspace/obstacle_space/version.hpp>
#include <obspace/scenarios/certify.hpp>
#include <obspace/scenarios/family.hpp>
#include <obspace/scenarios/records.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

namespace obspace::scenarios {
namespace {

constexpr double kMaxScale = 50.0;
constexpr int kFormat = 2;               // certificate file format (1: obspace 0.2, no identity)
constexpr double kLeadTolerance = 1e-6;  // [s] a slice's lead time matches a certified one
constexpr std::size_t kMaxLeadTimes = 2000;

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// The KDE grid a generator's identity names (its own or its base's), for memory estimates.
double gridOf(const Identity& id) {
  for (const char* key : {"grid", "base.grid"}) {
    const std::string v = id.value(key);
    if (!v.empty())
      return std::stod(v);
  }
  return 0.0;
}

void validate(const CertifyConfig& c, const Identity& identity, bool moves) {
  if (c.method.samples < Samples::kMinCount)
    throw InvalidInput("certify: at least " + std::to_string(Samples::kMinCount) + " samples");
  if (c.alphas.empty())
    throw InvalidInput("certify: no alpha given");
  for (double a : c.alphas)
    requireAlpha(a);
  if (c.calibration_instances < 0)
    throw InvalidInput("certify: calibration instances must be >= 0 (0: the default)");
  if (c.threads < 0)
    throw InvalidInput("certify: threads must be >= 0 (0: all cores)");
  const int K = c.calibration_instances > 0
                    ? c.calibration_instances
                    : defaultCalibration(c.rule, c.delta, c.confidence_delta);
  certificateRank(static_cast<std::size_t>(K), c.rule, c.delta, c.confidence_delta);
  if (c.truth < 1000)
    throw InvalidInput("certify: at least 1000 truth samples per instance");
  if (!c.lead_times.empty() && !moves)
    throw InvalidInput("certify: " + c.family +
                       " obstacles do not move: a certificate covers every time, --lead-times "
                       "does not apply");
  if (c.lead_times.size() > kMaxLeadTimes)
    throw InvalidInput("certify: at most " + std::to_string(kMaxLeadTimes) + " lead times");
  for (std::size_t k = 0; k < c.lead_times.size(); ++k) {
    const double t = c.lead_times[k];
    if (!std::isfinite(t) || t < 0.0 || (k > 0 && !(t > c.lead_times[k - 1] + kLeadTolerance)))
      throw InvalidInput("certify: lead times must be finite, >= 0 s and increasing");
  }
  // Each worker holds one instance's truth and visible samples and a zero-padded KDE grid.
  const double grid = 2.0 * gridOf(identity);
  requireMemory(resolveThreads(c.threads) *
                    (16.0 * (static_cast<double>(c.truth) + static_cast<double>(c.method.samples)) +
                     48.0 * grid * grid),
                "certify (truth, samples, grid, threads)");
}

std::string rankText(const Certificate& c) {
  return c.rule == CertificateRule::kConditional
             ? "scale = k-th smallest needed scale of K tasks, k the smallest with "
               "P(Binomial(K, 1 - delta) <= k - 1) >= 1 - confidence_delta"
             : "scale = k-th smallest needed scale of K tasks, k = ceil((K + 1)(1 - delta))";
}

// The old (format 1) file's fields as the command that remakes it.
std::string remakeCommand(const nlohmann::json& j) {
  std::ostringstream cmd;
  cmd << "obspace certify --method " << j.value("method", std::string("METHOD")) << ":"
      << j.value("samples", 100) << " --family " << j.value("family", std::string("FAMILY"));
  if (j.contains("alphas") && j.at("alphas").is_array()) {
    cmd << " --alphas ";
    for (std::size_t k = 0; k < j.at("alphas").size(); ++k)
      cmd << (k ? "," : "") << j.at("alphas")[k].get<double>();
  }
  cmd << " --out FILE";
  return cmd.str();
}

}  // namespace

std::string ruleName(CertificateRule rule) {
  return rule == CertificateRule::kConditional ? "conditional" : "marginal";
}

CertificateRule parseRule(std::string_view name) {
  if (name == "conditional")
    return CertificateRule::kConditional;
  if (name == "marginal")
    return CertificateRule::kMarginal;
  throw InvalidInput("unknown certificate rule '" + std::string(name) +
                     "' (known: conditional, marginal)");
}

std::size_t conformalRank(std::size_t calibration_tasks, double delta) {
  if (!(delta > 0.0 && delta < 1.0))
    throw InvalidInput("delta must be in (0, 1)");
  const double k = std::ceil((static_cast<double>(calibration_tasks) + 1.0) * (1.0 - delta) - 1e-9);
  if (k > static_cast<double>(calibration_tasks)) {
    throw InvalidInput("the marginal rule at delta " + number(delta) + " needs at least " +
                       std::to_string(minimumCalibration(CertificateRule::kMarginal, delta, 0.0)) +
                       " calibration instances (have " + std::to_string(calibration_tasks) + ")");
  }
  return static_cast<std::size_t>(std::max(1.0, k));
}

std::size_t conditionalRank(std::size_t calibration_tasks, double delta, double confidence_delta) {
  if (!(delta > 0.0 && delta < 1.0))
    throw InvalidInput("delta must be in (0, 1)");
  if (!(confidence_delta > 0.0 && confidence_delta < 1.0))
    throw InvalidInput("the confidence delta must be in (0, 1)");
  const std::size_t need =
      minimumCalibration(CertificateRule::kConditional, delta, confidence_delta);
  if (calibration_tasks < need) {
    throw InvalidInput("the conditional rule at delta " + number(delta) + " and confidence delta " +
                       number(confidence_delta) + " needs at least " + std::to_string(need) +
                       " calibration instances (have " + std::to_string(calibration_tasks) + ")");
  }
  return static_cast<std::size_t>(
      toleranceRank(static_cast<int>(calibration_tasks), 1.0 - delta, confidence_delta));
}

std::size_t minimumCalibration(CertificateRule rule, double delta, double confidence_delta) {
  if (!(delta > 0.0 && delta < 1.0))
    throw InvalidInput("delta must be in (0, 1)");
  if (rule == CertificateRule::kMarginal)
    return static_cast<std::size_t>(std::max(1.0, std::ceil(1.0 / delta - 1.0 - 1e-9)));
  if (!(confidence_delta > 0.0 && confidence_delta < 1.0))
    throw InvalidInput("the confidence delta must be in (0, 1)");
  // The rank exists once P(Binomial(K, 1 - delta) <= K - 1) = 1 - (1 - delta)^K >= 1 - cd.
  return static_cast<std::size_t>(
      std::max(1.0, std::ceil(std::log(confidence_delta) / std::log1p(-delta) - 1e-9)));
}

int defaultCalibration(CertificateRule rule, double delta, double confidence_delta) {
  return static_cast<int>(
      std::max<std::size_t>(100, minimumCalibration(rule, delta, confidence_delta)));
}

std::size_t certificateRank(std::size_t calibration_tasks, CertificateRule rule, double delta,
                            double confidence_delta) {
  return rule == CertificateRule::kConditional
             ? conditionalRank(calibration_tasks, delta, confidence_delta)
             : conformalRank(calibration_tasks, delta);
}

double certifiedQuantile(std::vector<double> scores, CertificateRule rule, double delta,
                         double confidence_delta) {
  const std::size_t k = certificateRank(scores.size(), rule, delta, confidence_delta);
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

// ---- Certificate --------------------------------------------------------------------------------

bool Certificate::coversLeadTime(double t) const {
  if (!family_moves)
    return true;
  return std::any_of(lead_times.begin(), lead_times.end(),
                     [&](double l) { return std::abs(l - t) <= kLeadTolerance; });
}

std::string Certificate::leadTimesText() const {
  if (!family_moves)
    return "every time (static family)";
  if (lead_times.empty())
    return "the family's sampling time only";
  std::string out = "lead times ";
  for (std::size_t k = 0; k < lead_times.size(); ++k) {
    if (lead_times.size() > 8 && k == 3) {
      out += ", ...";
      k = lead_times.size() - 2;
      continue;
    }
    out += (k ? ", " : "") + number(lead_times[k]);
  }
  return out + " s";
}

namespace {
std::size_t alphaIndex(const Certificate& c, double alpha) {
  for (std::size_t k = 0; k < c.alphas.size(); ++k) {
    if (std::abs(c.alphas[k] - alpha) < 1e-12)
      return k;
  }
  std::string known;
  for (double a : c.alphas)
    known += (known.empty() ? "" : ", ") + number(a);
  throw InvalidInput(c.where() + "the certificate does not cover alpha " + number(alpha) +
                     " (certified: " + known + ")");
}
}  // namespace

double Certificate::scaleAt(double alpha) const {
  if (family_moves && !lead_times.empty())
    throw InvalidInput(where() + "the certificate covers " + leadTimesText() +
                       ", not the family's sampling time");
  return scales.at(0).at(alphaIndex(*this, alpha));
}

double Certificate::scaleFor(const Identity& generator, Eigen::Index samples, double alpha,
                             std::optional<double> lead_time, const std::string& family,
                             const std::string& lead_time_option) const {
  requireFor(generator, samples);
  if (!family.empty())
    requireFamily(family);
  if (!family_moves) {
    if (lead_time)
      throw InvalidInput(lead_time_option + ": the certificate's family (" + this->family +
                         ") does not move: its certificate covers every time");
    return scaleAt(alpha);
  }
  if (!lead_time) {
    if (!lead_times.empty())
      throw InvalidInput(where() + "the certificate covers " + leadTimesText() +
                         ": say which one the samples describe with " + lead_time_option);
    return scaleAt(alpha);
  }
  return scaleAt(alpha, *lead_time);
}

double Certificate::scaleAt(double alpha, double lead_time) const {
  const std::size_t a = alphaIndex(*this, alpha);
  if (!family_moves)
    return scales.at(0).at(a);
  for (std::size_t k = 0; k < lead_times.size(); ++k) {
    if (std::abs(lead_times[k] - lead_time) <= kLeadTolerance)
      return scales.at(k).at(a);
  }
  throw InvalidInput(where() + "the certificate covers " + leadTimesText() + ", not " +
                     number(lead_time) + " s");
}

void Certificate::requireFor(const Identity& generator, Eigen::Index n) const {
  const std::string diff = identity.difference(generator, "in the certificate", "here");
  if (!diff.empty()) {
    throw InvalidInput(where() + "the certificate is for another generator: " + diff +
                       " (certificate: " + identity.text() + "; here: " + generator.text() + ")");
  }
  if (n != samples) {
    throw InvalidInput(where() + "the certificate is for " + label() + ", not " +
                       std::to_string(n) + " samples");
  }
}

void Certificate::requireFamily(const std::string& f) const {
  if (f != family)
    throw InvalidInput(where() + "the certificate is for family " + family + ", not " + f);
}

double neededScale(const ObstacleSpace& space, const PointMatrix& truth, double alpha) {
  if (space.scaled(kMaxScale).coverage(truth) <= alpha)
    return std::numeric_limits<double>::infinity();
  return coverageScale(space, truth, alpha, 1.0 / kMaxScale, kMaxScale);
}

// ---- certify ------------------------------------------------------------------------------------

namespace {

// Calibration instance k's needed scale at every lead time and alpha (index l * alphas + a).
std::vector<double> certifyJob(const CertifyConfig& config, const Family& family,
                               const Generator& generator, int k) {
  const std::uint64_t s =
      streamSeed("certify/instance", config.seed, static_cast<std::uint64_t>(k));
  const InstancePtr instance = family.instance(s);
  const bool at_times = !config.lead_times.empty();
  const std::size_t na = config.alphas.size();
  const std::size_t nl = at_times ? config.lead_times.size() : 1;
  std::vector<double> out(nl * na);
  for (std::size_t l = 0; l < nl; ++l) {
    Rng truth_rng(at_times ? streamSeed("certify/truth-at", s, config.seed, l)
                           : streamSeed("certify/truth", s, config.seed));
    Rng visible_rng(at_times ? streamSeed("certify/visible-at", s, config.seed, l)
                             : streamSeed("certify/visible", s, config.seed));
    const double t = at_times ? config.lead_times[l] : 0.0;
    const PointMatrix truth = at_times ? instance->sampleAt(t, config.truth, truth_rng)
                                       : instance->sample(config.truth, truth_rng);
    const Samples visible(at_times ? instance->sampleAt(t, config.method.samples, visible_rng)
                                   : instance->sample(config.method.samples, visible_rng));
    for (std::size_t a = 0; a < na; ++a) {
      const ObstacleSpace space = generator.generateSpace(visible, config.alphas[a]);
      out[l * na + a] = neededScale(space, truth, config.alphas[a]);
    }
  }
  return out;
}

// A certificate's header: what it certifies and how (no scales yet).
Certificate certificateHeader(const CertifyConfig& config, const Identity& identity, bool moves,
                              int K) {
  Certificate c;
  c.identity = identity;
  c.samples = config.method.samples;
  c.family = config.family;
  c.family_moves = moves;
  c.lead_times = config.lead_times;
  c.alphas = config.alphas;
  c.rule = config.rule;
  c.delta = config.delta;
  c.confidence_delta = config.rule == CertificateRule::kConditional ? config.confidence_delta : 0.0;
  c.calibration_instances = K;
  c.truth = config.truth;
  c.seed = config.seed;
  c.version = kVersion;
  return c;
}

// The certified scale at lead time l and alpha a from every instance's needed scale.
double certifiedScale(const CertifyConfig& config, const std::vector<std::vector<double>>& need,
                      std::size_t l, std::size_t a) {
  const std::size_t j = l * config.alphas.size() + a;
  std::vector<double> v;
  for (const std::vector<double>& record : need)
    v.push_back(record.at(j));
  const double scale = certifiedQuantile(v, config.rule, config.delta, config.confidence_delta);
  if (!std::isfinite(scale)) {
    const bool at_times = !config.lead_times.empty();
    throw InvalidInput(
        "certify: " + config.method.label() + " cannot be certified at alpha " +
        number(config.alphas[a]) +
        (at_times ? " and lead time " + number(config.lead_times[l]) + " s" : std::string()) +
        ": too many calibration tasks need more than a 50x scale");
  }
  return scale;
}

}  // namespace

Certificate certify(const CertifyConfig& config, const ProgressFn& progress) {
  const FamilyPtr family = makeFamily(config.family);  // throws naming the known families
  const GeneratorPtr generator =
      config.runtime.registry().make(config.method.method, config.method.options);
  validate(config, generator->identity(), family->moving());
  const int K = config.calibration_instances > 0
                    ? config.calibration_instances
                    : defaultCalibration(config.rule, config.delta, config.confidence_delta);
  // Job k: calibration instance k, every lead time and alpha. Every process gets every score.
  JobTable table;
  table.name = "certify";
  table.jobs = K;
  table.everyone = true;
  table.unit = "calibration instances";
  const std::vector<std::vector<double>> need = runJobs<std::vector<double>>(
      table, config.runtime.workers(resolveThreads(config.threads)), config.sharding, progress,
      [&](int k) { return certifyJob(config, *family, *generator, k); });

  Certificate c = certificateHeader(config, generator->identity(), family->moving(), K);
  const bool at_times = !config.lead_times.empty();
  for (std::size_t l = 0; l < (at_times ? config.lead_times.size() : 1); ++l) {
    std::vector<double> row;
    for (std::size_t a = 0; a < config.alphas.size(); ++a) {
      row.push_back(certifiedScale(config, need, l, a));
      if (progress)
        progress("certify: alpha " + number(config.alphas[a]) +
                 (at_times ? ", lead time " + number(config.lead_times[l]) + " s" : "") +
                 ": scale " + std::to_string(row.back()));
    }
    c.scales.push_back(std::move(row));
  }
  return c;
}

// ---- files --------------------------------------------------------------------------------------

std::string guaranteeSentence(const Certificate& c) {
  std::ostringstream s;
  const bool times = c.family_moves && !c.lead_times.empty();
  s << "For a fresh obstacle of family '" << c.family << "' and " << c.samples
    << " fresh visible samples of its position";
  if (c.family_moves)
    s << (times ? " at one of the certified lead times" : " at the family's sampling time");
  s << ", the " << c.method() << " obstacle space of the generator identified here, scaled about "
    << (c.method() == "multi" ? "each part's centroid" : "its centroid")
    << " by the certified scale of alpha" << (times ? " and that lead time" : "")
    << ", holds at least alpha of the obstacle's position distribution"
    << (times ? " at that time" : "") << " with probability at least " << 1.0 - c.delta;
  if (c.rule == CertificateRule::kConditional)
    s << "; this holds for this certificate with confidence " << 1.0 - c.confidence_delta
      << " over its calibration draw";
  else
    s << " on average over calibration draws (marginal rule), not for each certificate";
  s << ".";
  return s.str();
}

std::string certificateJson(const Certificate& c) {
  nlohmann::ordered_json j;
  j["kind"] = "obspace certificate";
  j["format"] = kFormat;
  j["identity"] = nlohmann::ordered_json::parse(identityJson(c.identity));
  j["method"] = c.method();
  j["samples"] = c.samples;
  j["family"] = c.family;
  j["family_moves"] = c.family_moves;
  j["lead_times"] = c.lead_times;
  j["covers"] = c.leadTimesText();
  j["alphas"] = c.alphas;
  j["scales"] = c.scales;
  j["rule"] = ruleName(c.rule);
  j["delta"] = c.delta;
  j["confidence_delta"] = c.confidence_delta;
  j["calibration_instances"] = c.calibration_instances;
  j["truth"] = c.truth;
  j["seed"] = c.seed;
  j["version"] = c.version;
  j["guarantee"] = guaranteeSentence(c);
  j["assumptions"] = {
      "exchangeability: the calibration obstacles (one fresh instance each, streams certify/*) "
      "and the new obstacle are independent draws of the family's generator",
      "the visible samples are independent draws of the obstacle's position distribution (at "
      "the lead time, for a moving family) and the generator is exactly the identified one",
      "coverage is measured on `truth` fresh samples of that distribution (at alpha 0.9 and "
      "20,000 samples, a standard error of about 0.2 percentage points)",
      "each lead time is certified on its own: the statement holds per space, not jointly over "
      "the slices of a track"};
  j["rank_rule"] = rankText(c);
  j["provenance"] = c.provenance.empty() ? nlohmann::ordered_json::object()
                                         : nlohmann::ordered_json::parse(c.provenance);
  return j.dump(2);
}

void saveCertificate(const std::filesystem::path& path, const Certificate& c) {
  writeFileAtomically(path.string(), certificateJson(c) + "\n");
}

namespace {

// The certificate's fields from its JSON (text: the file, for the identity in its own key order,
// which messages follow), after the kind, the identity and the format are checked.
Certificate certificateFrom(const nlohmann::json& j, const std::string& text,
                            const std::string& where) {
  if (!j.is_object() || j.value("kind", std::string()) != "obspace certificate")
    throw InvalidInput(where + ": not an obspace certificate");
  if (!j.contains("identity")) {
    throw InvalidInput(
        where + ": the certificate names no generator identity (made by obspace " +
        j.value("version", std::string("0.2")) +
        "), so it cannot be matched to a generator; regenerate it: " + remakeCommand(j));
  }
  if (j.value("format", 0) != kFormat)
    throw InvalidInput(where + ": certificate format " + std::to_string(j.value("format", 0)) +
                       " is not supported (" + std::to_string(kFormat) + " is)");
  Certificate c;
  c.source = where;
  c.identity = identityFromJson(nlohmann::ordered_json::parse(text).at("identity").dump(), where);
  c.samples = j.at("samples").get<Eigen::Index>();
  c.family = j.at("family").get<std::string>();
  c.family_moves = j.at("family_moves").get<bool>();
  c.lead_times = j.at("lead_times").get<std::vector<double>>();
  c.alphas = j.at("alphas").get<std::vector<double>>();
  c.scales = j.at("scales").get<std::vector<std::vector<double>>>();
  c.rule = parseRule(j.at("rule").get<std::string>());
  c.delta = j.at("delta").get<double>();
  c.confidence_delta = j.at("confidence_delta").get<double>();
  c.calibration_instances = j.at("calibration_instances").get<int>();
  c.truth = j.at("truth").get<Eigen::Index>();
  c.seed = j.at("seed").get<std::uint64_t>();
  c.version = j.at("version").get<std::string>();
  if (j.contains("provenance"))
    c.provenance = j.at("provenance").dump();
  return c;
}

// Throws unless the certificate's numbers make a certificate.
void checkCertificate(const Certificate& c, const std::string& where) {
  if (c.samples < Samples::kMinCount)
    throw InvalidInput(where + ": the sample count is below " + std::to_string(Samples::kMinCount));
  const std::size_t rows = c.lead_times.empty() ? 1 : c.lead_times.size();
  if (c.alphas.empty() || c.scales.size() != rows)
    throw InvalidInput(where + ": one row of scales per lead time is needed");
  if (!c.family_moves && !c.lead_times.empty())
    throw InvalidInput(where + ": lead times given for a static family");
  for (std::size_t k = 0; k < c.lead_times.size(); ++k) {
    if (!std::isfinite(c.lead_times[k]) || c.lead_times[k] < 0.0 ||
        (k > 0 && !(c.lead_times[k] > c.lead_times[k - 1])))
      throw InvalidInput(where + ": lead times must be finite, >= 0 and increasing");
  }
  for (const std::vector<double>& row : c.scales) {
    if (row.size() != c.alphas.size())
      throw InvalidInput(where + ": one scale per alpha is needed");
    for (double s : row) {
      if (!(s > 0.0) || !std::isfinite(s))
        throw InvalidInput(where + ": scales must be positive and finite");
    }
  }
  for (double a : c.alphas)
    requireAlpha(a);
  if (c.calibration_instances < 1)
    throw InvalidInput(where + ": calibration instances must be >= 1");
  certificateRank(static_cast<std::size_t>(c.calibration_instances), c.rule, c.delta,
                  c.rule == CertificateRule::kConditional ? c.confidence_delta : 0.0);
}

}  // namespace

Certificate loadCertificate(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw MissingFile(where + ": cannot open the certificate (not a file)");
  std::ifstream in(path);
  if (!in)
    throw InvalidInput(where + ": cannot open the certificate");
  try {
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    Certificate c = certificateFrom(nlohmann::json::parse(text), text, where);
    checkCertificate(c, where);
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(where + ": corrupt certificate (" + e.what() + ")");
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    if (what.rfind(where, 0) == 0)
      throw;
    throw InvalidInput(where + ": " + what);
  }
}

}  // namespace obspace::scenarios
