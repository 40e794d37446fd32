// obspace dataset / train: multi-label training data from the expert, and training the network.

#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>

#include <obspace/scenarios/dataset.hpp>

#include "common.hpp"

namespace obspace::cli {
namespace {

std::uint64_t fileChecksum(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : data)
    h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

}  // namespace

int runDataset(const DatasetArgs& a, const std::string& command) {
  scenarios::DatasetSpec spec;
  spec.family = a.family;
  spec.protocol = scenarios::parseProtocol(a.protocol);
  spec.instances = a.instances;
  spec.validation_instances = a.validation_instances;
  spec.seed = a.seed;
  spec.instance_seed = a.instance_seed;
  spec.pool = a.pool;
  spec.label_truth = a.label_truth;
  spec.label_frames = a.label_frames;
  spec.labels = a.labels;
  spec.threads = a.threads;
  spec.alphas = parseAlphas(a.alphas);
  spec.expert = a.generators;
  const double t0 = nowMs();
  Dataset d = scenarios::buildDataset(spec, [](const std::string& m) { std::cerr << m << '\n'; });
  d.command = command;
  saveDataset(a.out, d);
  std::fprintf(stderr, "dataset: %zu training and %zu validation instances in %.1f s -> %s\n",
               d.train.size(), d.validation.size(), (nowMs() - t0) / 1e3, a.out.c_str());
  return 0;
}

int runTrain(const TrainArgs& a, const std::string& command) {
  const Dataset d = loadDataset(a.data);
  TrainConfig cfg = a.config;
  cfg.checkpoint = a.checkpoint;
  cfg.resume = a.resume;
  const double t0 = nowMs();
  const std::shared_ptr<NnModel> model = trainModel(d, cfg, [](const TrainProgress& p) {
    std::fprintf(stderr,
                 "train: step %d loss %.5f held-out coverage error %.2f pp correctness %.1f%% "
                 "(uncalibrated) %.0f s\n",
                 p.step, p.loss, p.validation_mae_pp, 100.0 * p.validation_correctness,
                 p.elapsed_s);
  });
  auto manifest = nlohmann::json::parse(model->manifest());
  manifest["family"] = model->family();
  manifest["protocol"] = model->protocol();
  manifest["dataset_command"] = d.command;
  manifest["train_command"] = command;
  manifest["dataset_seed"] = d.seed;
  manifest["train_instances"] = d.train.size();
  manifest["validation_instances"] = d.validation.size();
  manifest["network"] = {{"d_model", cfg.net.d_model},         {"heads", cfg.net.heads},
                         {"layers", cfg.net.layers},           {"feedforward", cfg.net.feedforward},
                         {"head_hidden", cfg.net.head_hidden}, {"dropout", cfg.net.dropout}};
  manifest["wall_s"] = (nowMs() - t0) / 1e3;
  model->setManifest(manifest.dump());
  model->save(a.out);
  manifest["model_fnv1a64"] = fileChecksum(a.out);
  writeJson(a.out + ".json", manifest);
  std::fprintf(stderr, "train: calibrated scales");
  for (double s : model->scales())
    std::fprintf(stderr, " %.3f", s);
  std::fprintf(stderr, "; model -> %s (manifest %s.json)\n", a.out.c_str(), a.out.c_str());
  return 0;
}

int runCalibrate(const CalibrateArgs& a, const std::string& command) {
  const Dataset d = loadDataset(a.data);
  const std::shared_ptr<NnModel> model = NnModel::load(a.model);
  const std::vector<double> before = model->scales();
  const std::vector<double> scales = calibrateModel(*model, d, a.config);
  auto manifest = nlohmann::json::parse(model->manifest());
  manifest["scales"] = scales;
  manifest["calibration_correctness"] = a.config.calibration_correctness;
  manifest["calibration_margin_sigmas"] = a.config.calibration_margin_sigmas;
  manifest["validation_tasks_per_alpha"] = a.config.validation_tasks;
  manifest["calibrate_command"] = command;
  model->setManifest(manifest.dump());
  const std::string out = a.out.empty() ? a.model : a.out;
  model->save(out);
  manifest["model_fnv1a64"] = fileChecksum(out);
  writeJson(out + ".json", manifest);
  std::fprintf(stderr, "calibrate: scales");
  for (std::size_t k = 0; k < scales.size(); ++k)
    std::fprintf(stderr, " %.3f (was %.3f)", scales[k], before[k]);
  std::fprintf(stderr, " -> %s\n", out.c_str());
  return 0;
}

}  // namespace obspace::cli
