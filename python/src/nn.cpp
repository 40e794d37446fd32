// obspace._nn: the learned generator. Importing it loads LibTorch and registers `nn` in the
// package's generator registry (runtime.hpp, owned by obspace._core), so
// obspace.generate(..., method="nn") works after it.

#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <obspace/learned/nn.hpp>
#include <obspace/scenarios/evaluation.hpp>
#include <obspace/scenarios/family.hpp>
#include <obspace/scenarios/records.hpp>

#include <cstdlib>
#include <filesystem>

#include "arrays.hpp"
#include "runtime.hpp"

namespace {
// The folders a model name is looked for in first: OBSPACE_MODEL_DIR's, as the CLI (the package
// is the program here; the libraries read no environment).
std::vector<std::filesystem::path> modelDirs() {
  if (const char* env = std::getenv("OBSPACE_MODEL_DIR"); env != nullptr && *env != '\0')
    return {env};
  return {};
}
}  // namespace

PYBIND11_MODULE(_nn, m) {
  using namespace obspace;
  namespace py = pybind11;
  m.doc() = "obspace's learned generator (LibTorch); imported by obspace on the first nn request.";
  python::registerExceptions();
  python::PackageRuntime& runtime = python::packageRuntime();
  if (!runtime.registry->contains("nn"))
    registerLearnedGenerators(*runtime.registry, modelDirs());
  m.def(
      "configure_torch",
      [](int threads) {
        if (threads < 1 || threads > 256)
          throw InvalidInput("threads: 1 to 256 LibTorch threads");
        [[maybe_unused]] const TorchProcess torch(threads);  // this thread, and the allocator
        python::packageRuntime().worker_start = TorchProcess::workerStart(threads);
      },
      py::arg("threads"));
  m.def(
      "find_model", [](const std::string& name) { return findModel(name, modelDirs()).string(); },
      py::arg("name"));
  m.def("models", [] {
    py::module_ json = py::module_::import("json");
    py::list search;
    for (const auto& dir : modelSearchPath(modelDirs()))
      search.append(dir.string());
    py::dict shipped, identities;
    for (const ShippedModel& model : shippedModels(scenarios::familyNames(), modelDirs())) {
      if (!model.error.empty())
        throw InvalidInput(model.error);  // a shipped model that does not load is an error here
      shipped[py::str(model.name)] =
          model.path.empty() ? py::object(py::none()) : py::object(py::str(model.path.string()));
      if (model.identity)
        identities[py::str(model.name)] =
            json.attr("loads")(scenarios::identityJson(*model.identity));
    }
    py::dict out;
    out["search_path"] = search;
    out["shipped"] = shipped;
    out["identities"] = identities;
    return out;
  });
}
