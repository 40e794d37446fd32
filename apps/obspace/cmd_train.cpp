// obspace train: trains the network on a dataset and writes the model with its manifest.

#include <cstdio>
#include <memory>

#include <obspace/experiments/qualify.hpp>
#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/parallel.hpp>

#include "common.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

struct TrainArgs {
  std::string data, out;
  TrainConfig config;
  scenarios::FitSpec fit;
};

int runTrain(const TrainArgs& a, const Context& context) {
  const Dataset d = loadDataset(a.data);
  TrainConfig cfg = a.config;
  cfg.cluster = processes();
  cfg.threads = resolveThreads(cfg.threads);
  const TorchProcess torch(cfg.threads);
  const double t0 = nowMs();
  const std::shared_ptr<NnModel> model = trainModel(d, cfg, torch, [](const TrainProgress& p) {
    std::fprintf(stderr,
                 "%strain: step %d loss %.5f held-out coverage error %.2f pp correctness %.1f%% "
                 "(uncalibrated) %.0f s\n",
                 rankPrefix().c_str(), p.step, p.loss, p.validation_mae_pp,
                 100.0 * p.validation_correctness, p.elapsed_s);
  });
  if (!writesOutputs())
    return 0;  // every rank holds the same model; rank 0 writes it
  auto manifest = nlohmann::json::parse(model->manifest());
  manifest["family"] = model->family();
  manifest["protocol"] = model->protocol();
  manifest["dataset_command"] = d.command;
  manifest["train_command"] = context.command;
  manifest["dataset_seed"] = d.seed;
  manifest["train_instances"] = d.train.size();
  manifest["validation_instances"] = d.validation.size();
  manifest["network"] = {{"d_model", cfg.net.d_model},
                         {"heads", cfg.net.heads},
                         {"layers", cfg.net.layers},
                         {"feedforward", cfg.net.feedforward},
                         {"head_hidden", cfg.net.head_hidden},
                         {"dropout", cfg.net.dropout},
                         {"input", cfg.net.input},
                         {"output", cfg.net.output},
                         {"directions", cfg.net.directions}};
  manifest["wall_s"] = (nowMs() - t0) / 1e3;
  manifest["provenance"] = provenance(context, {{"seed", cfg.seed}, {"dataset_seed", d.seed}}, {});
  if (a.fit.tasks > 0) {
    configureTorch(1);  // the fit record does not depend on the core count
    scenarios::FitSpec fit = a.fit;
    if (d.instance_seed != 0)
      fit.instance_seed = d.instance_seed;
    FitRecord record =
        scenarios::measureFit(*model, fit, [](const std::string& m) { progressLine(m); });
    record.measured_by = context.command;
    model->setFit(record);
    manifest["fit"] = fitJson(model->fit());
  }
  saveModelWithManifest(*model, a.out, manifest);
  std::fprintf(stderr, "train: calibrated scales");
  for (double s : model->scales())
    std::fprintf(stderr, " %.3f", s);
  std::fprintf(stderr, "; model -> %s (manifest %s.json)\n", a.out.c_str(), a.out.c_str());
  return 0;
}

// train's network sizes.
void addNetworkOptions(CLI::App& app, NnConfig& net) {
  CLI::App* sub = &app;
  sub->add_option("--d-model", net.d_model, "embedding width (a multiple of --heads)")
      ->capture_default_str()
      ->check(CLI::Range(4, 4096));
  sub->add_option("--heads", net.heads, "attention heads")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  sub->add_option("--layers", net.layers, "encoder layers")
      ->capture_default_str()
      ->check(CLI::Range(1, 32));
  sub->add_option("--ff", net.feedforward, "feed-forward width")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  sub->add_option("--head-hidden", net.head_hidden, "head width")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  sub->add_option("--dropout", net.dropout, "dropout")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
}

// train's input, output, loss and sample-count options.
void addInputOutputOptions(CLI::App& app, TrainConfig& c) {
  CLI::App* sub = &app;
  sub->add_option("--normalization", c.normalization, "auto, fixed or set")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "fixed", "set"}));
  sub->add_option("--input", c.net.input,
                  "input normalisation: minmax (paper), whiten or whiten-scale")
      ->capture_default_str()
      ->check(CLI::IsMember({"minmax", "whiten", "whiten-scale"}));
  sub->add_option("--output", c.net.output, "output: quad (4 vertices) or support (K directions)")
      ->capture_default_str()
      ->check(CLI::IsMember({"quad", "support"}));
  sub->add_option("--directions", c.net.directions, "support output: directions K")
      ->capture_default_str()
      ->check(CLI::Range(3, 64));
  sub->add_option("--loss", c.loss, "auto, mse (multi-label, quad) or coverage (support)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "mse", "coverage"}));
  sub->add_option("--tail-z", c.coverage_tail_z, "coverage loss: tail of the needed scale aimed at")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 5.0));
  sub->add_option("--coverage-truth", c.coverage_truth, "coverage loss: held-out pool samples")
      ->capture_default_str()
      ->check(CLI::Range(20, 100000));
  sub->add_option("--visible", c.visible, "samples per input set")
      ->capture_default_str()
      ->check(CLI::Range(10, 100000));
  sub->add_option("--visible-min", c.visible_min, "fewest samples per set (0: --visible)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  sub->add_option("--visible-max", c.visible_max, "most samples per set (0: --visible)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
}

}  // namespace

Subcommand addTrain(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<TrainArgs>();
  TrainConfig& c = a->config;
  CLI::App* sub = parent.add_subcommand("train", "train the network on a dataset");
  sub->add_option("--data", a->data, "dataset file")->required();
  sub->add_option("--out", a->out, "model file to write (and FILE.json, its manifest)")->required();
  sub->add_option("--steps", c.steps, "optimiser steps (0: the untrained network, calibrated)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000000));
  sub->add_option("--batch", c.batch, "examples per step")
      ->capture_default_str()
      ->check(CLI::Range(1, 65536));
  sub->add_option("--targets", c.targets, "expert labels per example")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  sub->add_option("--lr", c.learning_rate, "initial learning rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--final-lr", c.final_learning_rate, "final learning rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  addNetworkOptions(*sub, c.net);
  addThreadsOption(*sub, c.threads, "LibTorch threads");
  sub->add_option("--fit-tasks", a->fit.tasks,
                  "visible sets per alpha for the fit record (docs/learning.md; 0: none, and nn "
                  "then refuses the model unless its fit check is off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000000));
  sub->add_option("--seed", c.seed, "seed")->capture_default_str();
  sub->add_option("--validate-every", c.validate_every,
                  "steps between validation reports (0: never)")
      ->check(CLI::Range(0, 100000000))
      ->capture_default_str();
  addCalibrationOptions(*sub, c);
  addInputOutputOptions(*sub, c);
  sub->add_option("--checkpoint", c.checkpoint, "checkpoint file written at each report");
  sub->add_option("--resume", c.resume, "continue from a checkpoint");
  return {sub, [a, context] { return runTrain(*a, context); }};
}

}  // namespace obspace::cli
