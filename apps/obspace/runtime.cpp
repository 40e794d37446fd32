// What the app owns (docs/architecture.md): the runtime it passes down to the libraries, and the
// one place it reads the model folder from the environment.

#include "common.hpp"

#include <cstdlib>

namespace obspace::cli {

std::vector<std::filesystem::path> modelDirs() {
  if (const char* env = std::getenv("OBSPACE_MODEL_DIR"); env != nullptr && *env != '\0')
    return {env};
  return {};
}

const Runtime& appRuntime() {
  static const Runtime runtime = [] {
    auto registry = std::make_shared<GeneratorRegistry>();
    registerLearnedGenerators(*registry, modelDirs());
    Runtime r;
    r.generators = std::move(registry);
    // One LibTorch thread per worker: one polygon at a time per worker is fastest, and results
    // do not depend on which worker runs a job.
    r.worker_start = TorchProcess::workerStart(1);
    return r;
  }();
  return runtime;
}

void configureTorch(int threads) {
  [[maybe_unused]] const TorchProcess torch(threads);
}

}  // namespace obspace::cli
