// obspace dataset: multi-label training data for the learned generator, labelled by the expert.

#include <cstdio>
#include <iostream>
#include <memory>

#include <obspace/experiments/dataset.hpp>

#include "common.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

struct DatasetArgs {
  scenarios::DatasetSpec spec;
  std::string protocol = scenarios::protocolName(scenarios::DatasetSpec{}.protocol), out;
  std::string alphas = joinList(scenarios::DatasetSpec{}.alphas);
};

int runDataset(const DatasetArgs& a, const Context& context, const CLI::App& app) {
  scenarios::DatasetSpec spec = a.spec;
  requireFamily(spec.family, "--family");
  spec.sharding = shardingOf(app, spec.sharding);
  spec.protocol = scenarios::parseProtocol(a.protocol);
  spec.alphas = parseAlphas(a.alphas);
  const double t0 = nowMs();
  Dataset d = scenarios::buildDataset(spec, [](const std::string& m) { progressLine(m); });
  if (!writesOutputs())
    return 0;  // rank 0 has every instance and writes
  d.command = context.command;
  d.provenance = provenance(context, {{"seed", spec.seed}, {"instance_seed", spec.instance_seed}},
                            {ExpertGenerator(spec.expert).identity()})
                     .dump();
  saveDataset(a.out, d);
  std::fprintf(stderr, "dataset: %zu training and %zu validation instances in %.1f s -> %s\n",
               d.train.size(), d.validation.size(), (nowMs() - t0) / 1e3, a.out.c_str());
  return 0;
}

}  // namespace

Subcommand addDataset(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<DatasetArgs>();
  scenarios::DatasetSpec& s = a->spec;
  CLI::App* sub = parent.add_subcommand("dataset", "multi-label training data from the expert");
  sub->add_option("--family", s.family, "motion, behavior or sensor")->required();
  sub->add_option("--protocol", a->protocol, "paper (one instance) or family (many)")
      ->capture_default_str();
  sub->add_option("--instances", s.instances, "family: training instances")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--validation-instances", s.validation_instances, "family: held-out instances")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--seed", s.seed, "seed of the training streams")->capture_default_str();
  sub->add_option("--instance-seed", s.instance_seed, "paper: the instance")->capture_default_str();
  sub->add_option("--pool", s.pool, "visible-sample pool per instance (0: automatic)")
      ->capture_default_str()
      ->check(CLI::Range(Eigen::Index{0}, Eigen::Index{1000000000000}));
  sub->add_option("--label-truth", s.label_truth, "samples the expert is tuned on (0: auto)")
      ->capture_default_str()
      ->check(CLI::Range(Eigen::Index{0}, Eigen::Index{1000000000000}));
  sub->add_option("--validation-truth", s.validation_truth,
                  "truth samples of each validation instance (0: auto)")
      ->capture_default_str()
      ->check(CLI::Range(Eigen::Index{0}, Eigen::Index{1000000000000}));
  sub->add_option("--label-frames", s.label_frames, "frames tuned per alpha")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  sub->add_option("--labels", s.labels,
                  "smallest tuned spaces kept per alpha (0: none, for the coverage loss)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  sub->add_option("--alphas", a->alphas, "confidence levels")->capture_default_str();
  addThreadsOption(*sub, s.threads, "worker threads");
  sub->add_option("--out", a->out, "dataset file to write (by convention under datasets/)")
      ->required();
  sub->add_option("--grid", s.expert.kde.grid_size, "the expert's KDE grid cells per axis")
      ->capture_default_str()
      ->check(CLI::Range(16, 2048));
  sub->add_option("--bandwidth-scale", s.expert.kde.bandwidth_scale,
                  "the expert's factor on Scott's bandwidth")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 1e3));
  sub->add_option("--expert-tolerance", s.expert.tolerance,
                  "the expert's allowed coverage above alpha")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.499999));
  addCheckpointOption(*sub, s.sharding);
  return {sub, [a, sub, context] { return runDataset(*a, context, *sub); }};
}

}  // namespace obspace::cli
