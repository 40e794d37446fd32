// obspace qualify: measures a model's fit record (how much of their own input its spaces hold on
// its own family) and writes it into the model, so nn can refuse spaces that do not fit.

#include <cstdio>
#include <memory>

#include <obspace/experiments/qualify.hpp>
#include <obspace/learned/nn.hpp>

#include "common.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

struct QualifyArgs {
  std::string model, out;
  scenarios::FitSpec spec;
};

int runQualify(const QualifyArgs& a, const Context& context) {
  const std::shared_ptr<NnModel> model = NnModel::load(findModel(a.model, modelDirs()));
  configureTorch(1);  // the record does not depend on the core count
  FitRecord fit =
      scenarios::measureFit(*model, a.spec, [](const std::string& m) { progressLine(m); });
  fit.measured_by = context.command;
  model->setFit(fit);
  auto manifest = nlohmann::json::parse(model->manifest());
  manifest["fit"] = fitJson(model->fit());
  manifest["fit_command"] = context.command;
  // What wrote the file as it is now (the weights are the training's: train_command).
  manifest["provenance"] = provenance(context, {{"seed", a.spec.seed}}, {});
  const std::string out = a.out.empty() ? findModel(a.model, modelDirs()).string() : a.out;
  saveModelWithManifest(*model, out, manifest);
  std::fprintf(stderr, "qualify: 0.1%% quantiles of in-sample coverage");
  for (std::size_t k = 0; k < model->fit().alphas.size(); ++k)
    std::fprintf(stderr, " %.2f: %.3f", model->fit().alphas[k], model->fit().coverage_q001[k]);
  std::fprintf(stderr, " (refused below each less %.2f) -> %s\n", kFitMargin, out.c_str());
  return 0;
}

}  // namespace

Subcommand addQualify(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<QualifyArgs>();
  scenarios::FitSpec& s = a->spec;
  CLI::App* sub = parent.add_subcommand(
      "qualify", "measure a model's fit record on its own family and write it into the model");
  sub->add_option("--model", a->model, "model file or name")->required();
  sub->add_option("--out", a->out, "write here instead of over the model");
  sub->add_option("--tasks", s.tasks, "visible sets per alpha (a 0.1% quantile: >= 1000)")
      ->capture_default_str()
      ->check(CLI::Range(1000, 10000000));
  sub->add_option("--instances", s.instances, "family models: fresh instances")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--instance-seed", s.instance_seed, "paper models: the one instance")
      ->capture_default_str();
  sub->add_option("--pool", s.pool, "samples per instance the sets are drawn from")
      ->capture_default_str()
      ->check(CLI::Range(200, 100000000));
  sub->add_option("--seed", s.seed, "seed of the streams qualify/*")->capture_default_str();
  addThreadsOption(*sub, s.threads, "threads drawing the instances");
  return {sub, [a, context] { return runQualify(*a, context); }};
}

}  // namespace obspace::cli
