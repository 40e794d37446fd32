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
      first != "example" && first != "evaluate" && first != "sample") {
    std::cerr << "obspace: error: unknown subcommand '" << first
              << "' (known: generate, compare, example, evaluate, sample)\n";
    return 2;
  }
  cli::EvaluateArgs ev;
  auto* evaluate = app.add_subcommand("evaluate", "the paper's evaluation protocol on one family");
  evaluate->add_option("--family", ev.family, "motion, behavior or sensor")->required();
  evaluate->add_option("--protocol", ev.protocol, "paper (one instance) or family (many)")
      ->capture_default_str();
  evaluate->add_option("--methods", ev.methods, "METHOD:SAMPLES list")->capture_default_str();
  evaluate->add_option("--alphas", ev.alphas, "comma-separated confidence levels")
      ->capture_default_str();
  evaluate->add_option("--tasks", ev.tasks, "tasks per alpha")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  evaluate->add_option("--truth", ev.truth, "truth samples per instance")
      ->capture_default_str()
      ->check(CLI::Range(1000, 100000000));
  evaluate->add_option("--seed", ev.seed, "seed of the task draws")->capture_default_str();
  evaluate->add_option("--instance-seed", ev.instance_seed, "paper protocol: the instance")
      ->capture_default_str();
  evaluate->add_option("--instances", ev.instances, "family protocol: instances")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  evaluate->add_option("--pool", ev.pool, "visible-sample pool per instance (0: automatic)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000000));
  evaluate->add_option("--threads", ev.threads, "worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  evaluate->add_option("--json", ev.json, "write the rows as JSON to FILE ('-': stdout)");
  evaluate->add_option("--markdown", ev.markdown, "write the tables as Markdown to FILE");
  evaluate->add_option("--figure", ev.figure, "draw task 0 to FILE.png or FILE.svg");
  evaluate->add_option("--figure-alpha", ev.figure_alpha, "alpha of the figure (default: first)");
  cli::addGeneratorOptions(*evaluate, ev.generators);

  std::string family, png, sample_out;
  std::uint64_t instance_seed = 2026;
  auto* sample = app.add_subcommand("sample", "draw samples of one instance of a family");
  sample->add_option("--family", family, "motion, behavior or sensor")->required();
  sample->add_option("--instance-seed", instance_seed, "the instance")->capture_default_str();
  sample->add_option("--seed", seed, "seed of the draw")->capture_default_str();
  sample->add_option("--n", count, "number of samples")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  sample->add_option("--out", sample_out,
                     "CSV file to write ('-': stdout, the default without --png)");
  sample->add_option("--png", png, "draw the samples and the instance to FILE.png or FILE.svg");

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
    if (evaluate->parsed())
      return cli::runEvaluate(ev);
    if (sample->parsed()) {
      if (sample_out.empty() && png.empty())
        sample_out = "-";
      return cli::runSample(family, instance_seed, seed, count, sample_out, png);
    }
  } catch (const InvalidInput& e) {
    std::cerr << "obspace: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "obspace: internal error: " << e.what() << '\n';
    return 3;
  }
  return 1;
}
