#pragma once
// The package's runtime (what the CLI's appRuntime is for the app, docs/architecture.md): the
// generator registry obspace's calls use and the worker-thread start that configure_torch sets.
// One per process, owned by obspace._core; _nn and _scene reach it through the capsule
// obspace._core._runtime (each extension module has its own hidden symbols, so a static in a
// shared header would be one per module). Read and changed with the GIL held.

#include <functional>
#include <memory>

#include <pybind11/pybind11.h>

#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/runtime.hpp>

namespace obspace::python {

struct PackageRuntime {
  std::shared_ptr<GeneratorRegistry> registry = std::make_shared<GeneratorRegistry>();
  std::function<void()> worker_start;
  Runtime runtime() const { return Runtime{registry, worker_start}; }
};

inline constexpr const char* kRuntimeCapsule = "obspace._runtime";

// The package's runtime, from _core's capsule (in _core itself: its own instance).
inline PackageRuntime& packageRuntime() {
  static PackageRuntime* const runtime = pybind11::module_::import("obspace._core")
                                             .attr("_runtime")
                                             .cast<pybind11::capsule>()
                                             .get_pointer<PackageRuntime>();
  return *runtime;
}

}  // namespace obspace::python
