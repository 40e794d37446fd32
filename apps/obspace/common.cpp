#include "common.hpp"
#include "processes.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>
#include <sstream>

#include <ompl/util/Console.h>

#include <obspace/obstacle_space/files.hpp>

namespace obspace::cli {

void addGeneratorOptions(CLI::App& app, GeneratorConfig& config) {
  app.add_option("--grid", config.kde.grid_size, "KDE grid cells per axis")
      ->capture_default_str()
      ->check(CLI::Range(16, 2048));
  app.add_option("--bandwidth-scale", config.kde.bandwidth_scale,
                 "factor on Scott's bandwidth n^(-1/6)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--ilp-frames", config.ilp_frames, "frames searched by ilp")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--optimal-frames", config.optimal_frames, "frames of optimal's coarse pass")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--optimal-refine", config.optimal_refine,
                 "frames optimal refines on the full grid (0: exhaustive over all frames)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app.add_option("--expert-frames", config.expert_frames, "frames tried by expert")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--expert-tolerance", config.expert_tolerance,
                 "expert: allowed coverage above alpha")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.5));
  app.add_option("--tolerance-delta", config.tolerance_delta,
                 "tolerance: allowed probability of coverage below alpha")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.999999));
  app.add_option("--tolerance-seed", config.tolerance_seed, "tolerance: seed of the sample split")
      ->capture_default_str();
  app.add_option("--multi-base", config.multi_base, "multi: the single-part method of each part")
      ->capture_default_str();
  app.add_option("--multi-parts", config.multi_parts, "multi: most parts (1: the base method)")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  app.add_option("--multi-prefer-fewer", config.multi_prefer_fewer,
                 "multi: k parts replace fewer only below this share of their area")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.0));
}

void addNnModelOptions(CLI::App& app, GeneratorConfig& config) {
  app.add_option("--nn-model", config.nn_model,
                 "nn: model file (default: the shipped model of the family and protocol)");
  app.add_flag("--nn-other-family", config.nn_any_family,
               "nn: accept a model trained for another family (to measure transfer)");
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

std::vector<double> parseAlphas(const std::string& list) {
  std::vector<double> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double a = 0.0;
    try {
      a = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw InvalidInput("alpha '" + item + "' is not a number");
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

namespace {

// OMPL's console messages to stderr (stdout carries results), warnings and errors only.
class StderrOutput final : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    if (level >= ompl::msg::LOG_WARN)
      std::cerr << "ompl: " << text << '\n';
  }
};

}  // namespace

void configureProcess() {
  static StderrOutput ompl_output;
  ompl::msg::useOutputHandler(&ompl_output);
  registerLearnedGenerators();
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
