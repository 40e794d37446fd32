// obspace generate: one obstacle space from a CSV of samples.

#include <iomanip>
#include <iostream>
#include <memory>

#include <obspace/learned/nn.hpp>
#include <obspace/scenarios/certify.hpp>

#include "common.hpp"

namespace obspace::cli {
namespace {

struct GenerateArgs {
  GeneratorConfig config;
  std::string method, input, json, certificate;
  double alpha = 0.0;
};

int runGenerate(const GenerateArgs& a) {
  requireAlpha(a.alpha);
  configureTorchRuntime(1);
  const GeneratorPtr generator =
      makeGenerator(a.method, a.config);  // unknown names fail before I/O
  const Samples samples(readPointsCsv(a.input));
  ObstacleSpace space = generator->generateSpace(samples, a.alpha);
  if (!a.certificate.empty()) {
    const scenarios::Certificate cert = scenarios::loadCertificate(a.certificate);
    cert.requireFor(a.method, samples.size());
    space = space.scaled(cert.scaleAt(a.alpha));
  }
  if (a.json != "-") {
    std::cout << std::setprecision(10) << a.method << " alpha=" << a.alpha
              << " area=" << space.area() << " parts=" << space.size()
              << " coverage_of_input=" << space.coverage(samples.points()) << '\n';
    for (std::size_t k = 0; k < space.size(); ++k) {
      if (space.size() > 1)
        std::cout << "part " << k << '\n';
      for (const Point2& v : space.parts()[k].vertices())
        std::cout << v.x() << ',' << v.y() << '\n';
    }
  }
  if (!a.json.empty())
    writeJson(a.json, polygonJson(a.method, a.alpha, space));
  return 0;
}

}  // namespace

Subcommand addGenerate(CLI::App& parent, const Context&) {
  auto a = std::make_shared<GenerateArgs>();
  CLI::App* sub =
      parent.add_subcommand("generate", "build one obstacle space from a CSV of x,y rows");
  sub->add_option("--method", a->method,
                  "generator: " + joinList(GeneratorRegistry::instance().names()))
      ->required();
  sub->add_option("--model", a->config.nn_model,
                  "nn: model file, or a model name found in the model search path");
  sub->add_option("--family", a->config.nn_family,
                  "nn: the family the model must serve (without --model: its shipped model)");
  sub->add_option("--protocol", a->config.nn_protocol, "nn: which shipped model of the family")
      ->capture_default_str()
      ->check(CLI::IsMember({"paper", "family"}));
  sub->add_option("--alpha", a->alpha, "confidence level in (0, 1)")->required();
  sub->add_option("--input", a->input, "CSV file of x,y samples [m]")->required();
  sub->add_option(
      "--json", a->json,
      "write the space (parts, and vertices for one part) as JSON to FILE ('-': stdout)");
  sub->add_option("--certificate", a->certificate,
                  "scale the space by this certificate (obspace certify) for its method, sample "
                  "count and alpha");
  addGeneratorOptions(*sub, a->config);
  return {sub, [a] { return runGenerate(*a); }};
}

}  // namespace obspace::cli
