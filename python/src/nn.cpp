// obspace._nn: the learned generator. Importing it loads LibTorch and registers `nn` in the
// generator registry that obspace._core uses (one registry: both modules link the same
// libobspace_obstacle_space), so obspace.generate(..., method="nn") works after it.

#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <obspace/learned/nn.hpp>
#include <obspace/scenarios/evaluation.hpp>
#include <obspace/scenarios/family.hpp>
#include <obspace/scenarios/records.hpp>

#include "arrays.hpp"

PYBIND11_MODULE(_nn, m) {
  using namespace obspace;
  namespace py = pybind11;
  m.doc() = "obspace's learned generator (LibTorch); imported by obspace on the first nn request.";
  python::registerExceptions();
  registerLearnedGenerators();
  m.def(
      "configure_torch",
      [](int threads) {
        if (threads < 1 || threads > 256)
          throw InvalidInput("threads: 1 to 256 LibTorch threads");
        configureTorchRuntime(threads);
      },
      py::arg("threads"));
  m.def(
      "find_model", [](const std::string& name) { return findModel(name).string(); },
      py::arg("name"));
  m.def("models", [] {
    py::module_ json = py::module_::import("json");
    py::list search;
    for (const auto& dir : modelSearchPath())
      search.append(dir.string());
    py::dict shipped, identities;
    for (const std::string& family : scenarios::familyNames())
      for (const scenarios::Protocol p :
           {scenarios::Protocol::kPaper, scenarios::Protocol::kFamily}) {
        const std::string protocol = scenarios::protocolName(p);
        const std::string name = shippedModelName(family, protocol);
        try {
          const auto path = shippedModelPath(family, protocol);
          NnOptions o;
          o.model = path.string();
          shipped[py::str(name)] = path.string();
          identities[py::str(name)] =
              json.attr("loads")(scenarios::identityJson(NnGenerator(o).identity()));
        } catch (const MissingFile&) {
          shipped[py::str(name)] = py::none();
        }
      }
    py::dict out;
    out["search_path"] = search;
    out["shipped"] = shipped;
    out["identities"] = identities;
    return out;
  });
}
