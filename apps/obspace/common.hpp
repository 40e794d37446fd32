#pragma once
// Shared pieces of the obspace CLI: option groups, output helpers, the example distribution.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/obstacle_space.hpp>

namespace obspace::cli {

/// Adds the KDE and frame-search options shared by every generating subcommand.
void addGeneratorOptions(CLI::App& app, GeneratorConfig& config);
/// Adds --nn-model and --nn-other-family (commands without their own --model: evaluate, certify).
void addNnModelOptions(CLI::App& app, GeneratorConfig& config);

/// Adds the held-out validation and calibration options shared by train and calibrate.
void addCalibrationOptions(CLI::App& app, TrainConfig& config);

/// {"method", "alpha", "vertices": [[x, y], ...], "area"} for one polygon.
/// {method, alpha, parts: [[[x, y], ...], ...], area (of the union)}, plus vertices for one part.
nlohmann::json polygonJson(const std::string& method, double alpha, const ObstacleSpace& space);

/// Writes JSON to a file, or to stdout for "-"; throws InvalidInput if the file cannot be written.
void writeJson(const std::string& path, const nlohmann::json& json);

/// Parses "0.8,0.9" into alphas, each checked to lie in (0, 1).
std::vector<double> parseAlphas(const std::string& list);

/// Milliseconds since an arbitrary epoch (steady clock).
double nowMs();

/// n samples of the bundled example distribution (docs/method.md): positions of an aircraft-like
/// obstacle 20 s into a turn (radius about 1.2 km) flown with uncertain speed and turn rate [m].
PointMatrix exampleSamples(int n, std::uint64_t seed);

/// Comma-separated list -> items; throws InvalidInput naming the option on an empty entry.
std::vector<std::string> splitList(const std::string& list, const std::string& option);
/// Items -> comma-separated list (for option defaults taken from library config structs).
std::string joinList(const std::vector<std::string>& items);
std::string joinList(const std::vector<double>& values);

/// FNV-1a 64 of a file's bytes (recorded in model manifests).
std::uint64_t fileChecksum(const std::string& path);

/// Writes text to a file, or to stdout for "-"; throws InvalidInput if it cannot be written.
void writeText(const std::string& path, const std::string& text);

/// One subcommand: its CLI11 app, whose options are bound to the subcommand's own arguments
/// (defaults from the library's config structs), and the function that runs it once parsed.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// What a subcommand may need besides its options: the command line as typed (for manifests and
/// reports).
struct Context {
  std::string command;
};

// One registration function per subcommand, each in its own cmd_<name>.cpp.
Subcommand addGenerate(CLI::App& parent, const Context& context);
Subcommand addCompare(CLI::App& parent, const Context& context);
Subcommand addExample(CLI::App& parent, const Context& context);
Subcommand addSample(CLI::App& parent, const Context& context);
Subcommand addEvaluate(CLI::App& parent, const Context& context);
Subcommand addCertify(CLI::App& parent, const Context& context);
Subcommand addDataset(CLI::App& parent, const Context& context);
Subcommand addTrain(CLI::App& parent, const Context& context);
Subcommand addCalibrate(CLI::App& parent, const Context& context);
Subcommand addPlan(CLI::App& parent, const Context& context);
Subcommand addModels(CLI::App& parent, const Context& context);

/// Every subcommand's registration function, in the order --help lists them.
using AddFn = Subcommand (*)(CLI::App&, const Context&);
inline constexpr AddFn kSubcommands[] = {addGenerate,  addCompare, addExample, addSample,
                                         addEvaluate,  addCertify, addDataset, addTrain,
                                         addCalibrate, addPlan,    addModels};

/// Process-wide settings of the app (never made by the libraries): OMPL's console messages to
/// stderr (warnings and errors) and the learned generator registered. Subcommands that run
/// LibTorch also call configureTorchRuntime (threads, allocator).
void configureProcess();

/// If the first argument is a word that names no subcommand, says so on stderr and returns true.
bool unknownSubcommand(const CLI::App& app, int argc, char** argv);

/// Runs the parsed subcommand, turning InvalidInput into exit code 2 and other errors into 3.
int runParsed(const std::vector<Subcommand>& subcommands);

}  // namespace obspace::cli
