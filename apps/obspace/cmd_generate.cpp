// obspace generate: one obstacle space from a CSV of samples.

#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include <obspace/learned/nn.hpp>
#include <obspace/scenarios/certify.hpp>

#include "common.hpp"

namespace obspace::cli {
namespace {

struct GenerateArgs {
  GeneratorFlags flags;
  std::string method, input, json, certificate, family;
  double alpha = 0.0;
  double lead_time = std::nan("");
};

int runGenerate(const GenerateArgs& a, const Context& context) {
  requireAlpha(a.alpha);
  if (!a.family.empty())
    requireFamily(a.family, "--family");
  std::optional<scenarios::Certificate> cert;
  if (!a.certificate.empty())
    cert = scenarios::loadCertificate(a.certificate);
  configureTorch(1);
  MethodOptions options = routeOptions(a.flags, {a.method}).front();
  // The samples' family: as given, else the certificate's (applying it asserts that family).
  const std::string family = !a.family.empty() ? a.family : cert ? cert->family : "";
  if (!family.empty())
    options.context["family"] = family;
  // bad options fail before I/O
  const GeneratorPtr generator = appRuntime().registry().make(a.method, options);
  const Samples samples(readPointsCsv(a.input));
  ObstacleSpace space = generator->generateSpace(samples, a.alpha);
  double scale = 1.0;
  if (!a.certificate.empty()) {
    // refused unless it is for exactly this generator, sample count, family and lead time
    scale = cert->scaleFor(generator->identity(), samples.size(), a.alpha,
                           std::isnan(a.lead_time) ? std::nullopt : std::optional(a.lead_time),
                           a.family, "--lead-time");
    space = space.scaled(scale);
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
  if (!a.json.empty()) {
    nlohmann::json out = polygonJson(a.method, a.alpha, space);
    out["input"] = a.input;
    out["coverage_of_input"] = space.coverage(samples.points());
    out["identity"] = identityObject(generator->identity());
    if (!a.certificate.empty()) {
      out["certificate"] = a.certificate;
      out["certified_scale"] = scale;
    }
    out["provenance"] = provenance(context, nlohmann::json::object(), {generator->identity()});
    writeJson(a.json, out);
  }
  return 0;
}

}  // namespace

Subcommand addGenerate(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<GenerateArgs>();
  CLI::App* sub =
      parent.add_subcommand("generate", "build one obstacle space from a CSV of x,y rows");
  sub->add_option("--method", a->method, "generator: " + joinList(appRuntime().registry().names()))
      ->required();
  sub->add_option("--family", a->family,
                  "the family the samples are from: nn's shipped model (without --model) or the "
                  "family its model must serve; checked against --certificate (default: the "
                  "certificate's family)");
  sub->add_option("--alpha", a->alpha, "confidence level in (0, 1)")->required();
  sub->add_option("--input", a->input, "CSV file of x,y samples [m]")->required();
  sub->add_option(
      "--json", a->json,
      "write the space (parts, and vertices for one part) as JSON to FILE ('-': stdout)");
  sub->add_option("--certificate", a->certificate,
                  "scale the space by this certificate (obspace certify), refused unless it is for "
                  "this generator (method, options, model), sample count, family and alpha");
  sub->add_option("--lead-time", a->lead_time,
                  "with a certificate of a moving family: the lead time [s] the samples describe");
  addGeneratorFlags(*sub, a->flags, NnFlags::kOwn);
  return {sub, [a, context] { return runGenerate(*a, context); }};
}

}  // namespace obspace::cli
