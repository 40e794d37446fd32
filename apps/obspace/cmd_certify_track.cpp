// obspace certify-track: track certificates of several generators on one family (one pass over
// the calibration instances serves them all).

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include <obspace/experiments/risk.hpp>

#include "common.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

struct CertifyTrackArgs {
  experiments::TrackCertifyConfig config;
  std::string methods = "nn", offsets = "0:0", out_dir;
};

// "LO:HI" or one number (LO = HI) [s].
std::pair<double, double> parseOffsets(const std::string& text) {
  const std::size_t colon = text.find(':');
  auto number = [&](const std::string& item) {
    const double v = parseNumber(item, "--offsets: LO:HI seconds, got");
    if (!std::isfinite(v))
      throw InvalidInput("--offsets: '" + text + "' is not LO:HI seconds");
    return v;
  };
  if (colon == std::string::npos)
    return {number(text), number(text)};
  return {number(text.substr(0, colon)), number(text.substr(colon + 1))};
}

int runCertifyTrack(const CertifyTrackArgs& a, const CLI::App& app, const Context& context) {
  experiments::TrackCertifyConfig config = a.config;
  config.runtime = appRuntime();
  requireFamily(config.family, "--family");
  config.methods = splitList(a.methods, "--methods");
  if (app.count("--offsets") > 0 || config.schedule.slice > 0.0)
    std::tie(config.schedule.offset_lo, config.schedule.offset_hi) = parseOffsets(a.offsets);
  configureTorch(1);
  std::vector<experiments::TrackCertificate> certs =
      experiments::certifyTracks(config, [](const std::string& line) { progressLine(line); });
  std::filesystem::create_directories(a.out_dir);
  for (experiments::TrackCertificate& c : certs) {
    c.provenance = provenance(context, {{"seed", config.seed}}, {c.identity}).dump();
    const std::filesystem::path path =
        std::filesystem::path(a.out_dir) / (c.method() + "_" + c.family + ".track.json");
    experiments::saveTrackCertificate(path, c);
    progressLine("certify-track: wrote " + path.string() + ": " + c.guarantee());
  }
  return 0;
}

}  // namespace

Subcommand addCertifyTrack(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<CertifyTrackArgs>();
  experiments::TrackCertifyConfig& c = a->config;
  CLI::App* sub = parent.add_subcommand(
      "certify-track",
      "track certificates for risk budgets: the scale at which a fresh obstacle's true track "
      "stays in its tube with probability at least a, for every level a <= K / (K + 1)");
  sub->add_option("--methods", a->methods, "comma-separated generators")->capture_default_str();
  sub->add_option("--family", c.family, "motion, behavior or sensor")->required();
  sub->add_option("--samples", c.samples, "visible samples per space")
      ->capture_default_str()
      ->check(CLI::Range(10, 100000));
  sub->add_option("--base-alpha", c.base_alpha, "the alpha each generator is asked for")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.999999));
  sub->add_option("--calibration-instances", c.calibration_instances,
                  "K, one fresh instance each; the highest level served is K / (K + 1)")
      ->capture_default_str()
      ->check(CLI::Range(19, 1000000));
  sub->add_option("--slice", c.schedule.slice, "moving families: the scene's slice [s]")
      ->check(CLI::Range(1e-3, 1e5));
  sub->add_option("--horizon", c.schedule.horizon, "moving families: the scene's horizon [s]")
      ->check(CLI::Range(1e-3, 1e5));
  sub->add_option("--offsets", a->offsets,
                  "moving families: LO:HI [s], the obstacles' time offsets covered (each "
                  "calibration instance draws one uniformly)");
  sub->add_option("--seed", c.seed, "seed of the calibration streams")->capture_default_str();
  addThreadsOption(*sub, c.threads, "worker threads");
  sub->add_option("--out-dir", a->out_dir, "writes METHOD_FAMILY.track.json here")->required();
  return {sub, [a, sub, context] { return runCertifyTrack(*a, *sub, context); }};
}

}  // namespace obspace::cli
