// obspace sample: draw samples of one instance of a family (a CSV, the instance's description,
// a picture).

#include <fstream>
#include <iostream>
#include <memory>

#include <obspace/scenarios/evaluation.hpp>
#include <obspace/scenarios/family.hpp>

#include "common.hpp"
#include "plot.hpp"

namespace obspace::cli {
namespace {

int runSample(const std::string& family, std::uint64_t instance_seed, std::uint64_t seed, int n,
              const std::string& out, const std::string& png, const Context& context) {
  const scenarios::FamilyPtr f = scenarios::makeFamily(family);
  const scenarios::InstancePtr instance = f->instance(instance_seed);
  scenarios::Rng rng(scenarios::streamSeed("sample", seed));
  const PointMatrix points = instance->sample(n, rng);
  if (!out.empty()) {
    if (out == "-") {
      writePointsCsv(std::cout, points);
    } else {
      std::ofstream file(out);
      if (!file)
        throw InvalidInput(out + ": cannot be opened for writing");
      writePointsCsv(file, points);
    }
  }
  if (out != "-")
    std::cout << instance->describe() << '\n';
  if (!png.empty()) {
    Picture pic;
    pic.title = family + " instance " + std::to_string(instance_seed) + ": " + std::to_string(n) +
                " samples";
    pic.truth = points;
    pic.sketch = instance->sketch();
    pic.fit_sketch = true;
    pic.footer = provenanceFooter(
        provenance(context, {{"seed", seed}, {"instance_seed", instance_seed}}, {}));
    drawPicture(png, pic);
  }
  return 0;
}

}  // namespace

Subcommand addSample(CLI::App& parent, const Context& context) {
  struct Args {
    std::string family, png, out;
    std::uint64_t instance_seed = scenarios::EvaluationConfig{}.instance_seed, seed = 1;
    int n = 2000;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = parent.add_subcommand("sample", "draw samples of one instance of a family");
  sub->add_option("--family", a->family, "motion, behavior or sensor")->required();
  sub->add_option("--instance-seed", a->instance_seed, "the instance")->capture_default_str();
  sub->add_option("--seed", a->seed, "seed of the draw")->capture_default_str();
  sub->add_option("--n", a->n, "number of samples")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--out", a->out, "CSV file to write ('-': stdout, the default without --png)");
  sub->add_option("--png", a->png, "draw the samples and the instance to FILE.png or FILE.svg");
  return {sub, [a, context] {
            const std::string out = a->out.empty() && a->png.empty() ? "-" : a->out;
            return runSample(a->family, a->instance_seed, a->seed, a->n, out, a->png, context);
          }};
}

}  // namespace obspace::cli
