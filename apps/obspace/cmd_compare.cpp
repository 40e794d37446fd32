// obspace compare: every listed method side by side on one sample file.

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "common.hpp"

namespace obspace::cli {
namespace {

struct CompareArgs {
  GeneratorFlags flags;
  std::string input, json, family, alphas = "0.8,0.9,0.95", methods = "bb,ilp,expert,optimal,gauss";
};

// The listed generators, with the family as their context when one is given.
std::vector<GeneratorPtr> compareGenerators(const CompareArgs& a,
                                            const std::vector<std::string>& names) {
  const std::vector<MethodOptions> options = routeOptions(a.flags, names);
  std::vector<GeneratorPtr> generators;
  for (std::size_t k = 0; k < names.size(); ++k) {
    MethodOptions o = options[k];
    if (!a.family.empty())
      o.context["family"] = a.family;
    generators.push_back(appRuntime().registry().make(names[k], o));
  }
  return generators;
}

// The KDE lower bound uses optimal's KDE when listed (the default KDE otherwise).
OptimalGenerator lowerBound(const std::vector<std::string>& names,
                            const std::vector<GeneratorPtr>& generators) {
  OptimalOptions bound_options;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == "optimal") {
      if (const auto* g = dynamic_cast<const OptimalGenerator*>(generators[k].get()))
        bound_options = g->options();
    }
  }
  return OptimalGenerator(bound_options);
}

// One alpha's table (into text) and JSON rows (into rows).
void compareAlpha(double alpha, const Samples& samples, const std::vector<std::string>& names,
                  const std::vector<GeneratorPtr>& generators, const OptimalGenerator& bound,
                  std::ostringstream& text, nlohmann::json& rows) {
  std::vector<ObstacleSpace> polygons;
  std::vector<double> ms;
  double optimal_area = 0.0;
  for (std::size_t k = 0; k < generators.size(); ++k) {
    const double t0 = nowMs();
    polygons.push_back(generators[k]->generateSpace(samples, alpha));
    ms.push_back(nowMs() - t0);
    if (names[k] == "optimal")
      optimal_area = polygons.back().area();
  }
  const double hdr = bound.hdrArea(samples, alpha);
  char line[256];
  std::snprintf(line, sizeof line,
                "\nalpha = %.3f   (KDE %.3f highest-density region: %.1f m^2, a lower bound)\n",
                alpha, alpha, hdr);
  text << line;
  std::snprintf(line, sizeof line, "| %-8s | %8s | %12s | %10s | %10s | %10s |\n", "method",
                "parts", "area [m^2]", "/ optimal", "coverage", "time [ms]");
  text << line
       << "|----------|----------|--------------|------------|------------|----------"
          "--|\n";
  for (std::size_t k = 0; k < generators.size(); ++k) {
    const double area = polygons[k].area();
    const double coverage = polygons[k].coverage(samples.points());
    char ratio[32] = "-";
    if (optimal_area > 0.0)
      std::snprintf(ratio, sizeof ratio, "%.3f", area / optimal_area);
    std::snprintf(line, sizeof line, "| %-8s | %8zu | %12.1f | %10s | %9.2f%% | %10.2f |\n",
                  names[k].c_str(), polygons[k].size(), area, ratio, 100.0 * coverage, ms[k]);
    text << line;
    nlohmann::json row = polygonJson(names[k], alpha, polygons[k]);
    row["coverage_of_input"] = coverage;
    row["ms"] = ms[k];
    row["hdr_area"] = hdr;
    row["identity"] = identityObject(generators[k]->identity());
    rows.push_back(row);
  }
}

int runCompare(const CompareArgs& a, const Context& context) {
  const std::vector<double> levels = parseAlphas(a.alphas);
  const std::vector<std::string> names = splitList(a.methods, "--methods");
  if (!a.family.empty())
    requireFamily(a.family, "--family");
  configureTorch(1);
  const std::vector<GeneratorPtr> generators = compareGenerators(a, names);
  std::vector<Identity> identities;
  for (const GeneratorPtr& g : generators)
    identities.push_back(g->identity());
  const Samples samples(readPointsCsv(a.input));
  const OptimalGenerator bound = lowerBound(names, generators);
  std::ostringstream text;
  char line[256];
  std::snprintf(line, sizeof line, "obstacle spaces for %lld samples from %s\n",
                static_cast<long long>(samples.size()), a.input.c_str());
  text << line;
  nlohmann::json rows = nlohmann::json::array();
  for (double alpha : levels)
    compareAlpha(alpha, samples, names, generators, bound, text, rows);
  const nlohmann::json prov = provenance(context, nlohmann::json::object(), identities);
  text << "\ncoverage: share of the input samples inside each polygon (in-sample).\n"
       << provenanceFooter(prov) << '\n';
  // Tables go to stdout unless the JSON does (--json -): then stdout is JSON alone.
  if (a.json != "-")
    std::cout << text.str();
  if (!a.json.empty())
    writeJson(a.json, {{"input", a.input}, {"rows", rows}, {"provenance", prov}});
  return 0;
}

}  // namespace

Subcommand addCompare(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* sub = parent.add_subcommand("compare", "every listed method on one sample file");
  sub->add_option("--input", a->input, "CSV file of x,y samples [m]")->required();
  sub->add_option("--alphas", a->alphas, "comma-separated confidence levels")
      ->capture_default_str();
  sub->add_option("--methods", a->methods,
                  "comma-separated generators (nn: with --family or "
                  "--model)")
      ->capture_default_str();
  sub->add_option("--family", a->family,
                  "the family the samples are from (nn: its shipped model without --model)");
  sub->add_option("--json", a->json,
                  "write all polygons as JSON to FILE ('-': stdout, and no tables)");
  addGeneratorFlags(*sub, a->flags, NnFlags::kOwn);
  return {sub, [a, context] { return runCompare(*a, context); }};
}

}  // namespace obspace::cli
