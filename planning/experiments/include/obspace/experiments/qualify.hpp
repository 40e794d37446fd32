#pragma once
/// \file
/// The fit record of a learned model (docs/learning.md, "Fit check"): how much of their own input
/// its spaces hold on the obstacles it was made for, measured on fresh draws of its family.

#include <cstdint>

#include <obspace/learned/nn.hpp>
#include <obspace/scenarios/evaluation.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// What measureFit draws (defaults: docs/learning.md).
struct FitSpec {
  int tasks = 2000;                    ///< visible sets per trained alpha
  int instances = 100;                 ///< family protocol: fresh instances ("qualify/instance")
  std::uint64_t instance_seed = 2026;  ///< paper protocol: the model's one instance
  Eigen::Index pool = 4000;            ///< samples per instance the visible sets come from
  Eigen::Index samples = 100;          ///< per set, for a model that accepts any count
  std::uint64_t seed = 1;              ///< streams "qualify/..."
  int threads = 0;                     ///< 0: all cores (drawing the instances)
};

/// Per trained alpha, the 0.1% quantile of the in-sample coverage of the model's calibrated
/// spaces over spec.tasks visible sets of its own family and protocol (sample counts uniform over
/// the model's accepted range, or spec.samples), task t on instance t % instances. Deterministic
/// for a spec whatever the thread count (LibTorch on one thread: TorchProcess(1)).
FitRecord measureFit(const NnModel& model, const FitSpec& spec,
                     const scenarios::ProgressFn& progress = {});

}  // namespace obspace::experiments

namespace obspace::scenarios {  // where these were before 0.4.0 (deprecated, removed in 0.5.0)
using experiments::FitSpec;
using experiments::measureFit;
}  // namespace obspace::scenarios
