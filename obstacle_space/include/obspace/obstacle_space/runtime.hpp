#pragma once
/// \file
/// What a program decides for obspace's libraries, passed down instead of held globally
/// (docs/architecture.md, "What the app owns"): where methods are found by name and what each
/// worker thread does first. The libraries read no environment variable and keep no mutable
/// process-wide state; a program builds one Runtime and puts it in the config structs.

#include <functional>
#include <memory>

#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/parallel.hpp>

namespace obspace {

/// The program's choices for one run.
struct Runtime {
  /// The generators methods are made from by name; null: builtinGenerators() (the classical
  /// ones, no `nn`: the learned library adds it to a registry the program owns).
  std::shared_ptr<const GeneratorRegistry> generators;
  /// Run first on every worker thread the libraries start (parallelFor); empty: nothing. A
  /// program running nn sets LibTorch's per-thread count here (TorchProcess::workerStart), so
  /// results do not depend on which thread runs a job.
  std::function<void()> worker_start;

  /// *generators, or builtinGenerators() when none is set.
  const GeneratorRegistry& registry() const;
  /// `threads` worker threads that run worker_start first.
  Workers workers(int threads) const { return Workers(threads, worker_start); }
};

}  // namespace obspace
