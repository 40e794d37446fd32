#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "common.hpp"

namespace obspace::cli {
namespace {

int runCompare(const GeneratorConfig& config, const std::string& input, const std::string& alphas,
               const std::string& methods, const std::string& json) {
  const std::vector<double> levels = parseAlphas(alphas);
  const std::vector<std::string> names = splitList(methods, "--methods");
  std::vector<GeneratorPtr> generators;
  for (const std::string& m : names)
    generators.push_back(makeGenerator(m, config));
  const Samples samples(readPointsCsv(input));
  const OptimalGenerator bound(config.kde);

  nlohmann::json rows = nlohmann::json::array();
  std::printf("obstacle spaces for %lld samples from %s\n", static_cast<long long>(samples.size()),
              input.c_str());
  for (double alpha : levels) {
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
    std::printf("\nalpha = %.3f   (KDE %.3f highest-density region: %.1f m^2, a lower bound)\n",
                alpha, alpha, hdr);
    std::printf("| %-8s | %8s | %12s | %10s | %10s | %10s |\n", "method", "parts", "area [m^2]",
                "/ optimal", "coverage", "time [ms]");
    std::printf("|%s|%s|%s|%s|%s|%s|\n", "----------", "----------", "--------------",
                "------------", "------------", "------------");
    for (std::size_t k = 0; k < generators.size(); ++k) {
      const double area = polygons[k].area();
      const double coverage = polygons[k].coverage(samples.points());
      char ratio[32] = "-";
      if (optimal_area > 0.0)
        std::snprintf(ratio, sizeof ratio, "%.3f", area / optimal_area);
      std::printf("| %-8s | %8zu | %12.1f | %10s | %9.2f%% | %10.2f |\n", names[k].c_str(),
                  polygons[k].size(), area, ratio, 100.0 * coverage, ms[k]);
      nlohmann::json row = polygonJson(names[k], alpha, polygons[k]);
      row["coverage_of_input"] = coverage;
      row["ms"] = ms[k];
      row["hdr_area"] = hdr;
      rows.push_back(row);
    }
  }
  std::printf("\ncoverage: share of the input samples inside each polygon (in-sample).\n");
  if (!json.empty())
    writeJson(json, {{"input", input}, {"rows", rows}});
  return 0;
}

}  // namespace

Subcommand addCompare(CLI::App& parent, const Context&) {
  struct Args {
    GeneratorConfig config;
    std::string input, json, alphas = "0.8,0.9,0.95", methods = "bb,ilp,expert,optimal,gauss";
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = parent.add_subcommand("compare", "every classical method on one sample file");
  sub->add_option("--input", a->input, "CSV file of x,y samples [m]")->required();
  sub->add_option("--alphas", a->alphas, "comma-separated confidence levels")
      ->capture_default_str();
  sub->add_option("--methods", a->methods, "comma-separated generators")->capture_default_str();
  sub->add_option("--json", a->json, "write all polygons as JSON to FILE ('-': stdout)");
  addGeneratorOptions(*sub, a->config);
  return {sub, [a] { return runCompare(a->config, a->input, a->alphas, a->methods, a->json); }};
}

}  // namespace obspace::cli
