#pragma once
// Shared pieces of the obspace CLI: option groups, output helpers, the example distribution.

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <obspace/obstacle_space/nn.hpp>
#include <obspace/obstacle_space/obstacle_space.hpp>

namespace obspace::cli {

/// Adds the KDE and frame-search options shared by every generating subcommand.
void addGeneratorOptions(CLI::App& app, GeneratorConfig& config);

/// {"method", "alpha", "vertices": [[x, y], ...], "area"} for one polygon.
nlohmann::json polygonJson(const std::string& method, double alpha, const ConvexPolygon& polygon);

/// Writes JSON to a file, or to stdout for "-"; throws InvalidInput if the file cannot be written.
void writeJson(const std::string& path, const nlohmann::json& json);

/// Parses "0.8,0.9" into alphas, each checked to lie in (0, 1).
std::vector<double> parseAlphas(const std::string& list);

/// Milliseconds since an arbitrary epoch (steady clock).
double nowMs();

/// n samples of the bundled example distribution (docs/method.md): positions of an aircraft-like
/// obstacle 20 s into a turn (radius about 1.2 km) flown with uncertain speed and turn rate [m].
PointMatrix exampleSamples(int n, std::uint64_t seed);

int runGenerate(const GeneratorConfig& config, const std::string& method, double alpha,
                const std::string& input, const std::string& json);
int runCompare(const GeneratorConfig& config, const std::string& input, const std::string& alphas,
               const std::string& methods, const std::string& json);
int runExample(int n, std::uint64_t seed, const std::string& out);

/// Options of `obspace evaluate`.
struct EvaluateArgs {
  std::string family;
  std::string protocol = "paper";
  std::string methods = "bb:100,bb:2000,ilp:100,ilp:2000,optimal:10000";
  std::string alphas = "0.8,0.85,0.9,0.95,0.99";
  int tasks = 1000;
  Eigen::Index truth = 100000;
  std::uint64_t seed = 1;
  std::uint64_t instance_seed = 2026;
  int instances = 50;
  Eigen::Index pool = 0;
  int threads = 0;
  std::string json, markdown, figure;
  double figure_alpha = 0.0;
  double calibrate = 0.0;
  int calibration_instances = 20, calibration_tasks = 100;
  GeneratorConfig generators;
};
int runEvaluate(const EvaluateArgs& args);
/// Options of `obspace dataset`.
struct DatasetArgs {
  std::string family, protocol = "paper", out, alphas = "0.8,0.85,0.9,0.95,0.99";
  int instances = 300, validation_instances = 40, label_frames = 32, labels = 16, threads = 0;
  std::uint64_t seed = 1, instance_seed = 2026;
  Eigen::Index pool = 0, label_truth = 0;
  GeneratorConfig generators;
};
int runDataset(const DatasetArgs& args, const std::string& command);

/// Options of `obspace train`.
struct TrainArgs {
  std::string data, out, checkpoint, resume;
  TrainConfig config;
};
int runTrain(const TrainArgs& args, const std::string& command);

/// Options of `obspace calibrate`.
struct CalibrateArgs {
  std::string model, data, out;
  TrainConfig config;
};
int runCalibrate(const CalibrateArgs& args, const std::string& command);

/// Options of `obspace plan`.
struct PlanArgs {
  std::string scene, methods = "nn,bb,ilp,optimal,gauss", json, markdown, png, ompl_log, command;
  int repetitions = 0, episodes = -1, threads = 2;
  std::uint64_t seed = 1;
};
int runPlan(const PlanArgs& args);

int runSample(const std::string& family, std::uint64_t instance_seed, std::uint64_t seed, int n,
              const std::string& out, const std::string& png);

}  // namespace obspace::cli
