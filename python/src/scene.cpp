// obspace._scene: planning scenes end to end (spaces, plans, Box2D flights), returning the report
// `obspace plan --json` writes, as JSON text that obspace.Scene turns into a dict. Links the
// experiments library (and so LibTorch): imported on the first Scene use.

#include <map>
#include <string>
#include <vector>

#include <ompl/util/Console.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <obspace/collision/collision.hpp>
#include <obspace/experiments/report.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/learned/nn.hpp>
#include <obspace/scenarios/records.hpp>

#include "arrays.hpp"
#include "runtime.hpp"

namespace {

using namespace obspace;
namespace py = pybind11;
using Options = std::map<std::string, std::map<std::string, std::string>>;

struct PlanArgs {
  std::vector<std::string> methods;
  Options options;
  int repetitions = 0, episodes = -1, threads = 2;
  std::uint64_t seed = 1, iterations = 0;
  std::vector<std::string> certificates;
  std::string command;
};

// What `obspace plan --scene S --json -` does with the same arguments, without the pictures.
std::string plan(experiments::Scene scene, const PlanArgs& a) {
  for (const std::string& cert : a.certificates)
    experiments::applyCertificate(scene, cert);
  if (a.iterations > 0)
    scene.plan_iterations = a.iterations;
  experiments::requireKnownMethods(scene.registry(), a.methods);
  experiments::PlanOptions opt;
  opt.methods = a.methods;
  for (const auto& [method, given] : a.options) {
    if (std::find(a.methods.begin(), a.methods.end(), method) == a.methods.end())
      throw InvalidInput("options: '" + method + "' is not one of the methods planned with");
    for (const auto& [key, value] : given)
      opt.options[method].set(key, value);
  }
  opt.repetitions = a.repetitions;
  opt.episodes = a.episodes;
  opt.seed = a.seed;
  opt.threads = a.threads;
  opt.worker_start = python::packageRuntime().worker_start;
  std::string report_json;
  {
    py::gil_scoped_release release;
    const experiments::PlanReport report = experiments::runScene(scene, opt);
    std::vector<Identity> every;
    const std::vector<Identity> identities = experiments::methodIdentities(scene, opt, &every);
    const std::string seeds = "{\"seed\": " + std::to_string(opt.seed) + "}";
    report_json =
        experiments::planReportJson(report, {opt.methods, a.certificates, {}, opt.seed}, identities,
                                    scenarios::provenanceJson(a.command, seeds, every));
  }
  return report_json;
}

// OMPL's messages on stderr from this level up, as the CLI sends them (from "warn").
void configureOmplOutput(const std::string& level) {
  const std::pair<const char*, ompl::msg::LogLevel> levels[] = {{"debug", ompl::msg::LOG_DEBUG},
                                                                {"info", ompl::msg::LOG_INFO},
                                                                {"warn", ompl::msg::LOG_WARN},
                                                                {"error", ompl::msg::LOG_ERROR},
                                                                {"none", ompl::msg::LOG_NONE}};
  for (const auto& [name, value] : levels) {
    if (level == name) {
      experiments::sendOmplMessagesToStderr(value);
      return;
    }
  }
  throw InvalidInput("level: one of debug, info, warn, error, none, not '" + level + "'");
}

}  // namespace

PYBIND11_MODULE(_scene, m) {
  m.doc() = "obspace's scene runner (links LibTorch); use obspace.Scene.";
  python::registerExceptions();
  py::module_::import("obspace._nn");  // nn in the package's registry
  py::class_<experiments::Scene>(m, "SceneData")
      .def_static(
          "load",
          [](const std::string& path) {
            return experiments::loadScene(path, python::packageRuntime().registry);
          },
          py::arg("path"))
      .def_readonly("name", &experiments::Scene::name)
      .def_readonly("path", &experiments::Scene::path)
      .def_readonly("alpha", &experiments::Scene::alpha)
      .def_readonly("planner", &experiments::Scene::planner)
      .def_property_readonly("obstacles",
                             [](const experiments::Scene& s) { return s.obstacles.size(); })
      .def_property_readonly("fixed_wing", &experiments::Scene::fixedWing);
  py::class_<PlanArgs>(m, "PlanArgs")
      .def(py::init<>())
      .def_readwrite("methods", &PlanArgs::methods)
      .def_readwrite("options", &PlanArgs::options)
      .def_readwrite("repetitions", &PlanArgs::repetitions)
      .def_readwrite("episodes", &PlanArgs::episodes)
      .def_readwrite("threads", &PlanArgs::threads)
      .def_readwrite("seed", &PlanArgs::seed)
      .def_readwrite("iterations", &PlanArgs::iterations)
      .def_readwrite("certificates", &PlanArgs::certificates)
      .def_readwrite("command", &PlanArgs::command);
  m.def("plan", &plan, py::arg("scene"), py::arg("args"));
  m.def("configure_ompl_output", &configureOmplOutput, py::arg("level"));
}
