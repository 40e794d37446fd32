#include "common.hpp"
#include "processes.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>
#include <set>
#include <sstream>

#include <ompl/util/Console.h>

#include <obspace/collision/collision.hpp>

#include <obspace/obstacle_space/files.hpp>
#include <obspace/obstacle_space/version.hpp>
#include <obspace/scenarios/family.hpp>
#include <obspace/scenarios/records.hpp>

namespace obspace::cli {

namespace {

// A generator flag: the option key it sets and the methods that read it.
struct FlagRoute {
  const char* flag;
  const char* key;
  std::vector<std::string> methods;
  const char* help;
};

// The flags every command with generators has.
const std::vector<FlagRoute>& commonRoutes() {
  static const std::vector<std::string> kde{"bb", "ilp", "expert", "optimal"};
  static const std::vector<FlagRoute> common{
      {"--grid", "grid", kde, "KDE grid cells per axis (bb, ilp, expert, optimal; default 128)"},
      {"--bandwidth-scale", "bandwidth_scale", kde, "factor on Scott's bandwidth (default 1)"},
      {"--ilp-frames", "frames", {"ilp"}, "frames searched by ilp (default 1)"},
      {"--optimal-frames", "frames", {"optimal"}, "frames of optimal's coarse pass (default 48)"},
      {"--optimal-refine",
       "refine",
       {"optimal"},
       "frames optimal refines on the full grid (0: exhaustive; default 2)"},
      {"--expert-frames", "frames", {"expert"}, "frames tried by expert (default 16)"},
      {"--expert-tolerance",
       "tolerance",
       {"expert"},
       "expert: allowed coverage above alpha (default 0.005)"},
      {"--tolerance-delta",
       "delta",
       {"tolerance"},
       "tolerance: allowed probability of coverage below alpha (default 0.05)"},
      {"--tolerance-seed",
       "seed",
       {"tolerance"},
       "tolerance: seed of the sample split (default 1)"},
      {"--multi-base",
       "base",
       {"multi"},
       "multi: the single-part method of each part (default ilp)"},
      {"--multi-parts", "parts", {"multi"}, "multi: most parts (1: the base method; default 3)"},
      {"--multi-prefer-fewer",
       "prefer_fewer",
       {"multi"},
       "multi: k parts replace fewer only below this share of their area (default 0.8)"},
      {"--nn-other-family",
       "any_family",
       {"nn"},
       "nn: on to accept a model trained for another family (to measure transfer)"},
      {"--nn-ensemble",
       "ensemble",
       {"nn"},
       "nn: more model files, comma-separated; the space is the Minkowski mean of every model's "
       "(docs/learning.md, Ensembles)"},
      {"--nn-fit-check",
       "fit_check",
       {"nn"},
       "nn: off to keep spaces that hold far less of their input than on the model's own family "
       "(default on; docs/learning.md)"}};
  return common;
}

const std::vector<FlagRoute>& flagRoutes(NnFlags nn) {
  static const std::vector<FlagRoute> own = [] {
    std::vector<FlagRoute> r = commonRoutes();
    r.push_back({"--model", "model", {"nn"}, "nn: model file, or a model name in the search path"});
    r.push_back({"--protocol", "protocol", {"nn"}, "nn: which shipped model: paper or family"});
    return r;
  }();
  static const std::vector<FlagRoute> prefixed = [] {
    std::vector<FlagRoute> r = commonRoutes();
    r.push_back({"--nn-model",
                 "model",
                 {"nn"},
                 "nn: model file (default: the shipped model of the family and protocol)"});
    return r;
  }();
  return nn == NnFlags::kOwn ? own : prefixed;
}

std::string listOf(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items)
    out += (out.empty() ? "" : ", ") + i;
  return out;
}

// A method name and, for multi, its base: "multi-nn" -> (multi, nn); "multi" -> (multi, base).
std::pair<std::string, std::string> splitMulti(const std::string& method, const std::string& base) {
  if (method.rfind("multi-", 0) == 0 && method.size() > 6)
    return {"multi", method.substr(6)};
  if (method == "multi")
    return {"multi", base.empty() ? "ilp" : base};
  return {method, ""};
}

}  // namespace

void addGeneratorFlags(CLI::App& app, GeneratorFlags& flags, NnFlags nn) {
  for (const FlagRoute& r : flagRoutes(nn)) {
    const std::string flag = r.flag;
    if (flag == "--nn-other-family") {  // a switch: given means on
      app.add_flag_function(
          flag, [&flags, flag](std::int64_t) { flags.given[flag] = "on"; }, r.help);
      continue;
    }
    app.add_option_function<std::string>(
           flag, [&flags, flag](const std::string& v) { flags.given[flag] = v; }, r.help)
        ->type_name("VALUE");
  }
  app.add_option("--option", flags.generic,
                 "any method option as METHOD.KEY=VALUE (e.g. ilp.padding=5, multi.base.grid=64; "
                 "docs/method.md lists them); repeatable")
      ->type_name("M.KEY=VALUE");
}

std::vector<MethodOptions> routeOptions(const GeneratorFlags& flags,
                                        const std::vector<std::string>& methods) {
  std::vector<MethodOptions> out(methods.size());
  const auto base_flag = flags.given.find("--multi-base");
  const std::string base = base_flag == flags.given.end() ? "" : base_flag->second;
  // Every flag either table has (a command registers one table, so only its flags are given).
  std::vector<const FlagRoute*> routes;
  for (const FlagRoute& r : flagRoutes(NnFlags::kOwn))
    routes.push_back(&r);
  for (const FlagRoute& r : flagRoutes(NnFlags::kPrefixed)) {
    if (std::string(r.flag) == "--nn-model")
      routes.push_back(&r);
  }
  for (const FlagRoute* r : routes) {
    const auto given = flags.given.find(r->flag);
    if (given == flags.given.end())
      continue;
    const auto reads = [&](const std::string& m) {
      return std::find(r->methods.begin(), r->methods.end(), m) != r->methods.end();
    };
    bool taken = false;
    for (std::size_t k = 0; k < methods.size(); ++k) {
      const auto [method, mbase] = splitMulti(methods[k], base);
      if (reads(method)) {
        if (std::string(r->key) == "base" && methods[k] != "multi")
          continue;  // multi-<base> names its base itself
        out[k].set(r->key, given->second);
        taken = true;
      } else if (!mbase.empty() && reads(mbase)) {
        out[k].set(std::string("base.") + r->key, given->second);
        taken = true;
      }
    }
    if (!taken) {
      throw InvalidInput(
          std::string(r->flag) + ": " +
          (methods.size() == 1 ? "method " + methods.front() + " does"
                               : "none of the methods (" + listOf(methods) + ") does") +
          " not read it (it is read by " + listOf(r->methods) + ", and by multi over them)");
    }
  }
  for (const std::string& entry : flags.generic) {
    const std::size_t dot = entry.find('.'), eq = entry.find('=');
    if (dot == std::string::npos || eq == std::string::npos || dot == 0 || dot > eq ||
        eq == dot + 1)
      throw InvalidInput("--option: '" + entry + "' is not METHOD.KEY=VALUE");
    const std::string method = entry.substr(0, dot);
    const std::string key = entry.substr(dot + 1, eq - dot - 1);
    const auto it = std::find(methods.begin(), methods.end(), method);
    if (it == methods.end())
      throw InvalidInput("--option " + entry + ": method " + method + " is not among " +
                         listOf(methods));
    out[static_cast<std::size_t>(it - methods.begin())].set(key, entry.substr(eq + 1));
  }
  return out;
}

void addThreadsOption(CLI::App& app, int& threads, const std::string& what) {
  app.add_option("--threads", threads, what + " (0: all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
}

void requireFamily(const std::string& family, const std::string& option) {
  const std::vector<std::string> known = scenarios::familyNames();
  if (std::find(known.begin(), known.end(), family) == known.end())
    throw InvalidInput(option + ": unknown family '" + family + "' (known: " + listOf(known) + ")");
}

nlohmann::json identityObject(const Identity& identity) {
  return nlohmann::json::parse(scenarios::identityJson(identity));
}

nlohmann::json provenance(const Context& context, const nlohmann::json& seeds,
                          const std::vector<Identity>& generators) {
  return nlohmann::json::parse(scenarios::provenanceJson(
      context.command, seeds.is_null() ? std::string() : seeds.dump(), generators));
}

std::string provenanceFooter(const nlohmann::json& p) {
  std::string revision = p.value("revision", std::string("unknown"));
  if (revision.size() > 12)
    revision = revision.substr(0, 12);
  if (p.value("dirty", false))
    revision += " (dirty)";
  std::string models;
  for (const auto& m : p.value("models", nlohmann::json::array()))
    models += (models.empty() ? "" : ", ") + m.value("name", std::string("?")) + " " +
              m.value("fnv1a64", std::string()).substr(0, 8);
  return "obspace " + p.value("obspace_version", std::string("?")) + ", revision " + revision +
         (models.empty() ? "" : ", models: " + models);
}

void addCalibrationOptions(CLI::App& app, TrainConfig& config) {
  app.add_option("--validation-tasks", config.validation_tasks, "held-out tasks per alpha")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--calibrate", config.calibration_correctness,
                 "share of held-out tasks each alpha is calibrated to cover")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
}

nlohmann::json polygonJson(const std::string& method, double alpha, const ObstacleSpace& space) {
  nlohmann::json parts = nlohmann::json::array();
  for (const ConvexPolygon& part : space.parts()) {
    nlohmann::json vertices = nlohmann::json::array();
    for (const Point2& v : part.vertices())
      vertices.push_back({v.x(), v.y()});
    parts.push_back(std::move(vertices));
  }
  nlohmann::json j{{"method", method}, {"alpha", alpha}, {"parts", parts}, {"area", space.area()}};
  if (space.size() == 1)
    j["vertices"] = parts[0];
  return j;
}

void writeJson(const std::string& path, const nlohmann::json& json) {
  if (path == "-") {
    std::cout << json.dump(2) << '\n';
    return;
  }
  writeFileAtomically(path, json.dump(2) + "\n");
}

double parseNumber(const std::string& item, const std::string& what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(item, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != item.size())
    throw InvalidInput(what + " '" + item + "' is not a number");
  return v;
}

std::vector<double> parseAlphas(const std::string& list) {
  std::vector<double> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const double a = parseNumber(item, "alpha");
    requireAlpha(a);
    out.push_back(a);
  }
  if (out.empty())
    throw InvalidInput("no alpha given");
  return out;
}

double nowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

PointMatrix exampleSamples(int n, std::uint64_t seed) {
  if (n < 1)
    throw InvalidInput("example sample count must be positive");
  // A Dubins-like flight: constant speed v ~ N(60, 4) m/s truncated to [50, 70], turn rate
  // w ~ N(0.05, 0.01) rad/s truncated to [0.03, 0.07], flown for 20 s from the origin heading +x,
  // plus 5 m of isotropic position noise. The result is a curved, skewed cloud: not Gaussian.
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> speed(60.0, 4.0), rate(0.05, 0.01), noise(0.0, 5.0);
  auto truncated = [&rng](std::normal_distribution<double>& d, double lo, double hi) {
    for (;;) {
      const double v = d(rng);
      if (v >= lo && v <= hi)
        return v;
    }
  };
  PointMatrix out(n, 2);
  constexpr double t = 20.0;
  for (int i = 0; i < n; ++i) {
    const double v = truncated(speed, 50.0, 70.0);
    const double w = truncated(rate, 0.03, 0.07);
    const double r = v / w;
    out(i, 0) = r * std::sin(w * t) + noise(rng);
    out(i, 1) = r * (1.0 - std::cos(w * t)) + noise(rng);
  }
  return out;
}

std::vector<std::string> splitList(const std::string& list, const std::string& option) {
  std::vector<std::string> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty())
      throw InvalidInput(option + ": empty entry in '" + list + "'");
    out.push_back(item);
  }
  if (out.empty())
    throw InvalidInput(option + ": empty list");
  return out;
}

std::string joinList(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items)
    out += (out.empty() ? "" : ",") + item;
  return out;
}

std::string joinList(const std::vector<double>& values) {
  std::vector<std::string> items;
  for (double v : values) {
    std::ostringstream s;
    s << v;
    items.push_back(s.str());
  }
  return joinList(items);
}

void writeText(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text;
    return;
  }
  writeFileAtomically(path, text);
}

std::uint64_t fileChecksum(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return fnv1a(data);
}

nlohmann::json fitJson(const FitRecord& fit) {
  return {{"alphas", fit.alphas},
          {"coverage_q001", fit.coverage_q001},
          {"tasks_per_alpha", fit.tasks},
          {"measured_by", fit.measured_by},
          {"margin", kFitMargin},
          {"rule",
           "nn refuses a space that holds less of its own input than coverage_q001 (at "
           "its alpha, interpolated) less margin"}};
}

void saveModelWithManifest(NnModel& model, const std::string& path, nlohmann::json manifest) {
  manifest.erase("model_fnv1a64");
  model.setManifest(manifest.dump());
  model.save(path);
  manifest["model_fnv1a64"] = model.checksum();
  writeJson(path + ".json", manifest);
}

void configureProcess() {
  collision::sendOmplMessagesToStderr(ompl::msg::LOG_WARN);  // warnings and errors only
}

bool unknownSubcommand(const CLI::App& app, int argc, char** argv) {
  // An unknown first word is a misspelt subcommand: say so (CLI11 would only say one is needed).
  const std::string first = argc > 1 ? argv[1] : "";
  if (first.empty() || first[0] == '-')
    return false;
  std::string known;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == first)
      return false;
    known += (known.empty() ? "" : ", ") + sub->get_name();
  }
  std::cerr << "obspace: error: unknown subcommand '" << first << "' (known: " << known << ")\n";
  return true;
}

int runParsed(const std::vector<Subcommand>& subcommands) {
  try {
    for (const Subcommand& sub : subcommands) {
      if (sub.app->parsed())
        return sub.run();
    }
  } catch (const InvalidInput& e) {
    progressLine(std::string("obspace: error: ") + e.what());
    return 2;
  } catch (const std::exception& e) {
    progressLine(std::string("obspace: internal error: ") + e.what());
    return 3;
  }
  return 1;
}

}  // namespace obspace::cli
