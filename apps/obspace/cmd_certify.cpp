// obspace certify: a split-conformal certificate of one generator on one family.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>

#include <obspace/experiments/scene.hpp>
#include <obspace/scenarios/certify.hpp>
#include <obspace/scenarios/records.hpp>

#include "common.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

struct CertifyArgs {
  scenarios::CertifyConfig config;
  GeneratorFlags flags;
  std::string method, out, alphas, lead_times;
  std::vector<std::string> scenes;  ///< --lead-times-from
  std::string rule = scenarios::ruleName(scenarios::CertifyConfig{}.rule);
};

// "3,5.5,8" or "START:STOP:STEP" (inclusive of STOP when the steps land on it).
std::vector<double> parseLeadTimes(const std::string& text) {
  std::vector<double> out;
  const std::vector<std::string> parts = splitList(text, "--lead-times");
  auto number = [&](const std::string& item) {
    const double v = parseNumber(item, "--lead-times:");
    if (!std::isfinite(v))
      throw InvalidInput("--lead-times: '" + item + "' is not a number");
    return v;
  };
  if (parts.size() == 1 && std::count(text.begin(), text.end(), ':') == 2) {
    const std::size_t a = text.find(':'), b = text.find(':', a + 1);
    const double start = number(text.substr(0, a)), stop = number(text.substr(a + 1, b - a - 1)),
                 step = number(text.substr(b + 1));
    if (!(step > 0.0) || stop < start || (stop - start) / step > 2000.0)
      throw InvalidInput(
          "--lead-times: START:STOP:STEP needs STEP > 0, STOP >= START and at most "
          "2000 steps");
    for (int k = 0; start + k * step <= stop + 1e-9 * std::max(1.0, std::abs(stop)); ++k)
      out.push_back(start + k * step);
    return out;
  }
  for (const std::string& p : parts)
    out.push_back(number(p));
  return out;
}

int runCertify(const CertifyArgs& a, const CLI::App& app, const Context& context) {
  scenarios::CertifyConfig config = a.config;
  config.sharding = shardingOf(app, config.sharding);
  config.runtime = appRuntime();
  requireFamily(config.family, "--family");
  const std::vector<scenarios::MethodSpec> m =
      scenarios::parseMethodList(a.method, appRuntime().registry());
  if (m.size() != 1)
    throw InvalidInput("--method: one METHOD:SAMPLES");
  config.method = m.front();
  config.method.options = routeOptions(a.flags, {config.method.method}).front();
  config.method.options.context["family"] = config.family;
  config.alphas = parseAlphas(a.alphas);
  config.rule = scenarios::parseRule(a.rule);
  if (config.rule == scenarios::CertificateRule::kMarginal && app.count("--confidence-delta") > 0)
    throw InvalidInput("--confidence-delta applies to the conditional rule only");
  if (!a.lead_times.empty())
    config.lead_times = parseLeadTimes(a.lead_times);
  // Every slice's lead time of the scenes' obstacles of this family (parsed, not built).
  for (const std::string& path : a.scenes) {
    std::ifstream in(path);
    if (!in)
      throw InvalidInput("--lead-times-from: " + path + ": scene file not found");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const experiments::Scene scene = experiments::parseScene(text, path, appRuntime().generators);
    for (const experiments::SceneObstacle& o : scene.obstacles) {
      if (o.family != config.family)
        continue;
      for (double t : scene.sliceTimes())
        config.lead_times.push_back(experiments::leadTime(o, t));
    }
  }
  std::sort(config.lead_times.begin(), config.lead_times.end());
  config.lead_times.erase(std::unique(config.lead_times.begin(), config.lead_times.end(),
                                      [](double x, double y) { return std::abs(x - y) <= 1e-6; }),
                          config.lead_times.end());
  configureTorch(1);
  scenarios::Certificate cert =
      scenarios::certify(config, [](const std::string& line) { progressLine(line); });
  if (!writesOutputs())
    return 0;
  nlohmann::json seeds{{"seed", config.seed}};
  cert.provenance = provenance(context, seeds, {cert.identity}).dump();
  if (a.out == "-")
    std::cout << scenarios::certificateJson(cert) << '\n';
  else
    scenarios::saveCertificate(a.out, cert);
  progressLine("certify: " + scenarios::guaranteeSentence(cert));
  return 0;
}

}  // namespace

Subcommand addCertify(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<CertifyArgs>();
  a->alphas = joinList(a->config.alphas);  // the default from CertifyConfig
  scenarios::CertifyConfig& c = a->config;
  CLI::App* sub = parent.add_subcommand(
      "certify", "certify a generator on a family: a scale per alpha with a stated guarantee");
  sub->add_option("--method", a->method, "METHOD:SAMPLES, e.g. gauss:100")->required();
  sub->add_option("--family", c.family, "motion, behavior or sensor")->required();
  sub->add_option("--alphas", a->alphas, "comma-separated confidence levels")
      ->capture_default_str();
  sub->add_option("--delta", c.delta, "allowed probability of coverage below alpha")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.999999));
  sub->add_option("--rule", a->rule,
                  "conditional (the statement holds for this certificate with confidence "
                  "1 - --confidence-delta) or marginal (holds on average over calibrations, not "
                  "per certificate)")
      ->capture_default_str()
      ->check(CLI::IsMember({"conditional", "marginal"}));
  sub->add_option("--confidence-delta", c.confidence_delta,
                  "conditional rule: the chance that this calibration draw is a bad one")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.999999));
  sub->add_option("--calibration-instances", c.calibration_instances,
                  "K: calibration tasks, one on each fresh instance (0: max(100, the rule's "
                  "minimum))")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  sub->add_option("--truth", c.truth, "truth samples per calibration instance and lead time")
      ->capture_default_str()
      ->check(CLI::Range(1000, 100000000));
  sub->add_option("--lead-times", a->lead_times,
                  "moving families: the lead times [s] to certify, '3,5.5,8' or 'START:STOP:STEP' "
                  "(default: the family's own sampling time)");
  sub->add_option("--lead-times-from", a->scenes,
                  "moving families: certify every slice's lead time of this scene's obstacles of "
                  "the family (with --lead-times, the union); repeatable");
  sub->add_option("--seed", c.seed, "seed of the calibration streams")->capture_default_str();
  addThreadsOption(*sub, c.threads, "worker threads");
  sub->add_option("--out", a->out, "certificate file to write (JSON; '-': stdout)")->required();
  addGeneratorFlags(*sub, a->flags, NnFlags::kPrefixed);
  addCheckpointOption(*sub, c.sharding);
  return {sub, [a, sub, context] { return runCertify(*a, *sub, context); }};
}

}  // namespace obspace::cli
