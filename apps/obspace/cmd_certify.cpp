// obspace certify: a split-conformal certificate of one method on one family.

#include <iostream>
#include <memory>

#include <obspace/scenarios/certify.hpp>

#include "common.hpp"
#include "processes.hpp"

namespace obspace::cli {

Subcommand addCertify(CLI::App& parent, const Context&) {
  struct Args {
    scenarios::CertifyConfig config;
    std::string method, out, alphas;
  };
  auto a = std::make_shared<Args>();
  a->alphas = joinList(a->config.alphas);  // the default from CertifyConfig
  scenarios::CertifyConfig& c = a->config;
  CLI::App* sub = parent.add_subcommand(
      "certify", "certify a method on a family: a scale per alpha with a stated (alpha, delta)");
  sub->add_option("--method", a->method, "METHOD:SAMPLES, e.g. gauss:100")->required();
  sub->add_option("--family", c.family, "motion, behavior or sensor")->required();
  sub->add_option("--alphas", a->alphas, "comma-separated confidence levels")
      ->capture_default_str();
  sub->add_option("--delta", c.delta, "allowed probability of coverage below alpha")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.999999));
  sub->add_option("--confidence-delta", c.confidence_delta,
                  "0: marginal split-conformal rule; > 0: training-conditional rule at this "
                  "confidence delta")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.999999));
  sub->add_option("--calibration-instances", c.calibration_instances,
                  "K: calibration tasks, one on each fresh instance")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--truth", c.truth, "truth samples per calibration instance")
      ->capture_default_str()
      ->check(CLI::Range(1000, 100000000));
  sub->add_option("--seed", c.seed, "seed of the calibration streams")->capture_default_str();
  sub->add_option("--threads", c.threads, "worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  sub->add_option("--out", a->out, "certificate file to write (JSON; '-': stdout)")->required();
  addGeneratorOptions(*sub, c.generators);
  addNnModelOptions(*sub, c.generators);
  addCheckpointOption(*sub, c.sharding);
  return {sub, [a, sub] {
            scenarios::CertifyConfig config = a->config;
            config.sharding = shardingOf(*sub, config.sharding);
            const std::vector<scenarios::MethodSpec> m = scenarios::parseMethodList(a->method);
            if (m.size() != 1)
              throw InvalidInput("--method: one METHOD:SAMPLES");
            config.method = m.front();
            config.alphas = parseAlphas(a->alphas);
            if (config.method.method == "nn" && config.generators.nn_family.empty())
              config.generators.nn_family = config.family;
            configureTorchRuntime(1);
            const scenarios::Certificate cert =
                scenarios::certify(config, [](const std::string& line) { progressLine(line); });
            if (!writesOutputs())
              return 0;
            if (a->out == "-")
              std::cout << scenarios::certificateJson(cert) << '\n';
            else
              scenarios::saveCertificate(a->out, cert);
            return 0;
          }};
}

}  // namespace obspace::cli
