#pragma once
/// \file
/// Building multi-label training sets for the learned generator from a family and the expert.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/scenarios/evaluation.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// What to put in a dataset (defaults: docs/learning.md).
struct DatasetSpec {
  std::string family;
  scenarios::Protocol protocol = scenarios::Protocol::kPaper;
  int instances = 300;                 ///< family protocol: training instances
  int validation_instances = 40;       ///< family protocol: held-out instances
  std::uint64_t seed = 1;              ///< training streams ("train/...")
  std::uint64_t instance_seed = 2026;  ///< paper protocol: the instance (as evaluate's default)
  Eigen::Index pool = 0;  ///< visible-sample pool per instance (0: 200,000 paper, 2,000 family)
  Eigen::Index label_truth =
      0;  ///< samples the expert is tuned on (0: 50,000 paper, 10,000 family)
  Eigen::Index validation_truth =
      0;                  ///< truth of validation instances (0: 50,000 paper, 20,000 family)
  int label_frames = 32;  ///< frames the expert is tuned in, per alpha
  int labels = 16;        ///< smallest tuned parallelograms kept per alpha (0: no expert labels)
  std::vector<double> alphas{0.8, 0.85, 0.9, 0.95, 0.99};
  int threads = 0;         ///< 0: all cores
  ExpertOptions expert{};  ///< KDE and tolerance of the expert (its frames: label_frames)
  /// Processes the instances spread over (cluster.hpp). Only process 0 gets the instances: the
  /// others return a dataset without them.
  Sharding sharding{};
};

/// The seed of training instance k ("train/instance"), and of validation instance k
/// ("train/validation-instance"): never equal to an evaluation instance's seed stream.
std::uint64_t trainingInstanceSeed(std::uint64_t seed, int k);
std::uint64_t validationInstanceSeed(std::uint64_t seed, int k);

/// Builds the dataset: instances, their pools and truth, and the expert labels.
Dataset buildDataset(const DatasetSpec& spec, const scenarios::ProgressFn& progress = {});

}  // namespace obspace::experiments

namespace obspace::scenarios {  // where these were before 0.4.0 (deprecated, removed in 0.5.0)
using experiments::buildDataset;
using experiments::DatasetSpec;
using experiments::trainingInstanceSeed;
using experiments::validationInstanceSeed;
}  // namespace obspace::scenarios
