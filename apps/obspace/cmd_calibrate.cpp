// obspace calibrate: recalibrates a model on its dataset's held-out tasks.

#include <cstdio>
#include <memory>

#include <obspace/experiments/qualify.hpp>
#include <obspace/learned/nn.hpp>

#include "common.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

struct CalibrateArgs {
  std::string model, data, out;
  TrainConfig config;
};

int runCalibrate(const CalibrateArgs& a, const Context& context) {
  const Dataset d = loadDataset(a.data);
  const std::shared_ptr<NnModel> model = NnModel::load(a.model);
  const std::vector<double> before = model->scales();
  configureTorch(1);  // as evaluate: results independent of the machine's core count
  const std::vector<double> scales = calibrateModel(*model, d, a.config);
  auto manifest = nlohmann::json::parse(model->manifest());
  manifest["scales"] = scales;
  manifest["calibration_correctness"] = a.config.calibration_correctness;
  manifest["calibration_margin_sigmas"] = a.config.calibration_margin_sigmas;
  manifest["validation_tasks_per_alpha"] = a.config.validation_tasks;
  manifest["calibrate_command"] = context.command;
  if (!model->fit().empty()) {  // the fit record measured the old scales: measure it again
    scenarios::FitSpec spec;
    spec.tasks = model->fit().tasks;
    if (d.instance_seed != 0)
      spec.instance_seed = d.instance_seed;
    FitRecord fit =
        scenarios::measureFit(*model, spec, [](const std::string& m) { progressLine(m); });
    fit.measured_by = context.command;
    model->setFit(fit);
    manifest["fit"] = fitJson(model->fit());
  }
  manifest["provenance"] = provenance(context, {{"seed", a.config.seed}}, {});
  const std::string out = a.out.empty() ? a.model : a.out;
  saveModelWithManifest(*model, out, manifest);
  std::fprintf(stderr, "calibrate: scales");
  for (std::size_t k = 0; k < scales.size(); ++k)
    std::fprintf(stderr, " %.3f (was %.3f)", scales[k], before[k]);
  std::fprintf(stderr, " -> %s\n", out.c_str());
  return 0;
}

}  // namespace

Subcommand addCalibrate(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<CalibrateArgs>();
  TrainConfig& c = a->config;
  CLI::App* sub =
      parent.add_subcommand("calibrate", "recalibrate a model on its dataset's held-out tasks");
  sub->add_option("--model", a->model, "model file")->required();
  sub->add_option("--data", a->data, "the dataset it was trained on")->required();
  sub->add_option("--out", a->out, "write here instead of over the model");
  addCalibrationOptions(*sub, c);
  sub->add_option("--margin", c.calibration_margin_sigmas,
                  "margin above alpha, in binomial sd of the held-out coverage")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 20.0));
  sub->add_option("--seed", c.seed, "seed of the held-out tasks (as in training)")
      ->capture_default_str();
  return {sub, [a, context] { return runCalibrate(*a, context); }};
}

}  // namespace obspace::cli
