#pragma once
// The tests' runtime (what the CLI's appRuntime is for the app): a registry of the classical
// generators and nn (the build tree's models, found beside the test binary), worker threads that
// each run LibTorch on one thread, and LibTorch on one thread on the calling thread. For test
// binaries that link obspace::learned.

#include <memory>

#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/runtime.hpp>

namespace obspace::test {

inline const Runtime& learnedRuntime() {
  static const Runtime runtime = [] {
    [[maybe_unused]] const TorchProcess torch(1);
    auto registry = std::make_shared<GeneratorRegistry>();
    registerLearnedGenerators(*registry);
    return Runtime{std::move(registry), TorchProcess::workerStart(1)};
  }();
  return runtime;
}

/// learnedRuntime()'s registry: the classical generators and nn.
inline const GeneratorRegistry& generators() {
  return learnedRuntime().registry();
}

}  // namespace obspace::test
