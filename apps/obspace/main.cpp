// obspace: command-line front end. Results go to stdout, errors to stderr as one line.

#include <iostream>

#include "common.hpp"

int main(int argc, char** argv) {
  using namespace obspace;
  CLI::App app{"obspace: probabilistic obstacle spaces from few samples"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "obspace 0.1.0");

  GeneratorConfig config;

  std::string method, input, json;
  double alpha = 0.0;
  auto* generate =
      app.add_subcommand("generate", "build one obstacle space from a CSV of x,y rows");
  generate->add_option("--method", method, "generator: bb, ilp, expert, optimal, gauss")
      ->required();
  generate->add_option("--alpha", alpha, "confidence level in (0, 1)")->required();
  generate->add_option("--input", input, "CSV file of x,y samples [m]")->required();
  generate->add_option("--json", json, "write the polygon as JSON to FILE ('-': stdout)");
  cli::addGeneratorOptions(*generate, config);

  std::string alphas = "0.8,0.9,0.95";
  std::string methods = "bb,ilp,expert,optimal,gauss";
  auto* compare = app.add_subcommand("compare", "every classical method on one sample file");
  compare->add_option("--input", input, "CSV file of x,y samples [m]")->required();
  compare->add_option("--alphas", alphas, "comma-separated confidence levels")
      ->capture_default_str();
  compare->add_option("--methods", methods, "comma-separated generators")->capture_default_str();
  compare->add_option("--json", json, "write all polygons as JSON to FILE ('-': stdout)");
  cli::addGeneratorOptions(*compare, config);

  int count = 2000;
  std::uint64_t seed = 1;
  std::string out = "-";
  auto* example = app.add_subcommand("example", "draw samples of the bundled example distribution");
  example->add_option("--n", count, "number of samples")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  example->add_option("--seed", seed, "random seed")->capture_default_str();
  example->add_option("--out", out, "CSV file to write ('-': stdout)")->capture_default_str();

  const std::string first = argc > 1 ? argv[1] : "";
  if (!first.empty() && first[0] != '-' && first != "generate" && first != "compare" &&
      first != "example") {
    std::cerr << "obspace: error: unknown subcommand '" << first
              << "' (known: generate, compare, example)\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "obspace: error: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    if (generate->parsed())
      return cli::runGenerate(config, method, alpha, input, json);
    if (compare->parsed())
      return cli::runCompare(config, input, alphas, methods, json);
    if (example->parsed())
      return cli::runExample(count, seed, out);
  } catch (const InvalidInput& e) {
    std::cerr << "obspace: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "obspace: internal error: " << e.what() << '\n';
    return 3;
  }
  return 1;
}
