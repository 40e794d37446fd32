// obspace example: samples of the bundled example distribution.

#include <fstream>
#include <iostream>
#include <memory>

#include "common.hpp"

namespace obspace::cli {

Subcommand addExample(CLI::App& parent, const Context&) {
  struct Args {
    int n = 2000;
    std::uint64_t seed = 1;
    std::string out = "-";
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub =
      parent.add_subcommand("example", "draw samples of the bundled example distribution");
  sub->add_option("--n", a->n, "number of samples")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--seed", a->seed, "random seed")->capture_default_str();
  sub->add_option("--out", a->out, "CSV file to write ('-': stdout)")->capture_default_str();
  return {sub, [a] {
            const PointMatrix points = exampleSamples(a->n, a->seed);
            if (a->out == "-") {
              writePointsCsv(std::cout, points);
              return 0;
            }
            std::ofstream file(a->out);
            if (!file)
              throw InvalidInput(a->out + ": cannot be opened for writing");
            writePointsCsv(file, points);
            return file ? 0 : 1;
          }};
}

}  // namespace obspace::cli
