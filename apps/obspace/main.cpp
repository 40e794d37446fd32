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
  generate->add_option("--method", method, "generator: bb, ilp, expert, optimal, gauss, nn")
      ->required();
  generate->add_option("--model", config.nn_model, "nn: model file");
  generate->add_option("--family", config.nn_family, "nn: the family the model must serve");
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
  evaluate
      ->add_option("--calibrate-to", ev.calibrate,
                   "compare at equal correctness: scale every method to this share (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.999999));
  evaluate
      ->add_option("--calibration-instances", ev.calibration_instances,
                   "family protocol: instances for --calibrate-to")
      ->capture_default_str();
  evaluate
      ->add_option("--calibration-tasks", ev.calibration_tasks,
                   "tasks per alpha for --calibrate-to")
      ->capture_default_str();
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

  cli::DatasetArgs ds;
  auto* dataset = app.add_subcommand("dataset", "multi-label training data from the expert");
  dataset->add_option("--family", ds.family, "motion, behavior or sensor")->required();
  dataset->add_option("--protocol", ds.protocol, "paper (one instance) or family (many)")
      ->capture_default_str();
  dataset->add_option("--instances", ds.instances, "family: training instances")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  dataset
      ->add_option("--validation-instances", ds.validation_instances, "family: held-out instances")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  dataset->add_option("--seed", ds.seed, "seed of the training streams")->capture_default_str();
  dataset->add_option("--instance-seed", ds.instance_seed, "paper: the instance")
      ->capture_default_str();
  dataset->add_option("--pool", ds.pool, "visible-sample pool per instance (0: automatic)")
      ->capture_default_str();
  dataset->add_option("--label-truth", ds.label_truth, "samples the expert is tuned on (0: auto)")
      ->capture_default_str();
  dataset->add_option("--label-frames", ds.label_frames, "frames tuned per alpha")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  dataset->add_option("--labels", ds.labels, "smallest tuned spaces kept per alpha")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  dataset->add_option("--alphas", ds.alphas, "confidence levels")->capture_default_str();
  dataset->add_option("--threads", ds.threads, "worker threads (0: all cores)")
      ->capture_default_str();
  dataset->add_option("--out", ds.out, "dataset file to write")->required();
  cli::addGeneratorOptions(*dataset, ds.generators);

  cli::TrainArgs tr;
  auto* train = app.add_subcommand("train", "train the network on a dataset");
  train->add_option("--data", tr.data, "dataset file")->required();
  train->add_option("--out", tr.out, "model file to write (and FILE.json, its manifest)")
      ->required();
  train->add_option("--steps", tr.config.steps, "optimiser steps")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  train->add_option("--batch", tr.config.batch, "examples per step")
      ->capture_default_str()
      ->check(CLI::Range(1, 65536));
  train->add_option("--targets", tr.config.targets, "expert labels per example")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  train->add_option("--lr", tr.config.learning_rate, "initial learning rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  train->add_option("--final-lr", tr.config.final_learning_rate, "final learning rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  train->add_option("--d-model", tr.config.net.d_model, "embedding width")->capture_default_str();
  train->add_option("--heads", tr.config.net.heads, "attention heads")->capture_default_str();
  train->add_option("--layers", tr.config.net.layers, "encoder layers")->capture_default_str();
  train->add_option("--ff", tr.config.net.feedforward, "feed-forward width")->capture_default_str();
  train->add_option("--head-hidden", tr.config.net.head_hidden, "head width")
      ->capture_default_str();
  train->add_option("--dropout", tr.config.net.dropout, "dropout")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
  train->add_option("--threads", tr.config.threads, "LibTorch threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  train->add_option("--seed", tr.config.seed, "seed")->capture_default_str();
  train->add_option("--validate-every", tr.config.validate_every, "steps between reports")
      ->capture_default_str();
  train->add_option("--validation-tasks", tr.config.validation_tasks, "held-out tasks per alpha")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  train
      ->add_option("--calibrate", tr.config.calibration_correctness,
                   "share of held-out tasks each alpha is calibrated to cover")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  train->add_option("--normalization", tr.config.normalization, "auto, fixed or set")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "fixed", "set"}));
  train->add_option("--checkpoint", tr.checkpoint, "checkpoint file written at each report");
  train->add_option("--resume", tr.resume, "continue from a checkpoint");

  cli::CalibrateArgs ca;
  auto* calibrate =
      app.add_subcommand("calibrate", "recalibrate a model on its dataset's held-out tasks");
  calibrate->add_option("--model", ca.model, "model file")->required();
  calibrate->add_option("--data", ca.data, "the dataset it was trained on")->required();
  calibrate->add_option("--out", ca.out, "write here instead of over the model");
  calibrate
      ->add_option("--validation-tasks", ca.config.validation_tasks, "held-out tasks per alpha")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  calibrate
      ->add_option("--calibrate", ca.config.calibration_correctness,
                   "share of held-out tasks each alpha is calibrated to cover")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  calibrate
      ->add_option("--margin", ca.config.calibration_margin_sigmas,
                   "margin above alpha, in binomial sd of the held-out coverage")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 20.0));
  calibrate->add_option("--seed", ca.config.seed, "seed of the held-out tasks (as in training)")
      ->capture_default_str();

  cli::PlanArgs pl;
  auto* plan = app.add_subcommand(
      "plan", "plan a scene with every method's obstacle spaces and fly the plans in Box2D");
  plan->add_option("--scene", pl.scene, "scene file (YAML, see docs/planning.md)")->required();
  plan->add_option("--methods", pl.methods, "comma-separated generators")->capture_default_str();
  plan->add_option("--repetitions", pl.repetitions, "planning runs per method (0: the scene's)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  plan->add_option("--episodes", pl.episodes, "flights per solved plan (-1: the scene's)")
      ->capture_default_str()
      ->check(CLI::Range(-1, 10000000));
  plan->add_option("--seed", pl.seed, "seed of the visible samples, planner and flights")
      ->capture_default_str();
  plan->add_option("--threads", pl.threads, "flight threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  plan->add_option("--json", pl.json, "write the results as JSON to FILE ('-': stdout)");
  plan->add_option("--markdown", pl.markdown, "write the table as Markdown to FILE ('-': stdout)");
  plan->add_option("--png", pl.png, "draw the scene, spaces and paths to FILE.png or FILE.svg");
  plan->add_option("--ompl-log", pl.ompl_log, "write OMPL's benchmark log (for Planner Arena)");

  // An unknown first word is a misspelt subcommand: say so (CLI11 would only say one is needed).
  const std::string first = argc > 1 ? argv[1] : "";
  if (!first.empty() && first[0] != '-') {
    std::string known;
    bool found = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      found = found || sub->get_name() == first;
      known += (known.empty() ? "" : ", ") + sub->get_name();
    }
    if (!found) {
      std::cerr << "obspace: error: unknown subcommand '" << first << "' (known: " << known
                << ")\n";
      return 2;
    }
  }

  std::string command = "build/bin/obspace";
  for (int k = 1; k < argc; ++k)
    command += std::string(" ") + argv[k];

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
    if (dataset->parsed())
      return cli::runDataset(ds, command);
    if (train->parsed())
      return cli::runTrain(tr, command);
    if (calibrate->parsed())
      return cli::runCalibrate(ca, command);
    if (plan->parsed()) {
      pl.command = command;
      return cli::runPlan(pl);
    }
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
