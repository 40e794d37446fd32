#pragma once
// Shared pieces of the obspace CLI: option groups, output helpers, the example distribution.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/obstacle_space.hpp>

namespace obspace::experiments {
struct TrafficConfig;
}  // namespace obspace::experiments

namespace obspace::cli {

/// The generator flags of a command as given (--grid, --ilp-frames, ..., --option M.KEY=VALUE):
/// routeOptions turns them into each listed method's options.
struct GeneratorFlags {
  std::map<std::string, std::string> given;  ///< flag ("--grid") -> value, only those given
  std::vector<std::string> generic;          ///< --option METHOD.KEY=VALUE entries
};

/// How a command names nn's flags: generate and compare have --model and --protocol (their
/// samples come from a file), evaluate and certify --nn-model (their own --protocol picks the
/// shipped model).
enum class NnFlags { kOwn, kPrefixed };

/// Adds the generator flags: KDE and frame searches, tolerance, multi, nn and --option.
void addGeneratorFlags(CLI::App& app, GeneratorFlags& flags, NnFlags nn);

/// Each listed method's options from the flags: a flag goes to every listed method that reads it
/// (multi-<base> and multi with --multi-base: to its base, as base.KEY); a flag no listed method
/// reads is refused naming the methods that would. The factories check values and ranges.
std::vector<MethodOptions> routeOptions(const GeneratorFlags& flags,
                                        const std::vector<std::string>& methods);

/// Adds --threads N with the meaning every subcommand shares: N worker threads, 0 all cores.
void addThreadsOption(CLI::App& app, int& threads, const std::string& what);

/// Throws InvalidInput naming the known families unless `family` is one.
void requireFamily(const std::string& family, const std::string& option);

/// Adds the held-out validation and calibration options shared by train and calibrate.
void addCalibrationOptions(CLI::App& app, TrainConfig& config);

/// {"method", "alpha", "vertices": [[x, y], ...], "area"} for one polygon.
/// {method, alpha, parts: [[[x, y], ...], ...], area (of the union)}, plus vertices for one part.
nlohmann::json polygonJson(const std::string& method, double alpha, const ObstacleSpace& space);

/// Writes JSON to a file, or to stdout for "-"; throws InvalidInput if the file cannot be written.
void writeJson(const std::string& path, const nlohmann::json& json);

/// The whole of item as a number (std::stod), else InvalidInput "WHAT 'ITEM' is not a number".
double parseNumber(const std::string& item, const std::string& what);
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

/// A fit record as the manifest shows it.
nlohmann::json fitJson(const FitRecord& fit);

/// Saves the model with `manifest` embedded (without its checksum), then the sidecar
/// FILE.json: the manifest plus model_fnv1a64, the checksum of the file as written.
void saveModelWithManifest(NnModel& model, const std::string& path, nlohmann::json manifest);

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
  std::string command;            ///< "build/bin/obspace ARGS..." (shell-quoted where needed)
  std::vector<std::string> args;  ///< the arguments after the program name, as given
};

/// The provenance object every output JSON carries (docs/architecture.md, "Provenance"):
/// obspace version, source revision and dirty flag, the command line, the seeds, and the identity
/// of every generator used with the models they read.
nlohmann::json provenance(const Context& context, const nlohmann::json& seeds,
                          const std::vector<Identity>& generators);

/// The one-line footer of Markdown tables and pictures: version, revision and model names.
std::string provenanceFooter(const nlohmann::json& provenance);

/// The identity as JSON (scenarios::identityJson, parsed).
nlohmann::json identityObject(const Identity& identity);

// One registration function per subcommand, each in its own cmd_<name>.cpp.
Subcommand addGenerate(CLI::App& parent, const Context& context);
Subcommand addCompare(CLI::App& parent, const Context& context);
Subcommand addExample(CLI::App& parent, const Context& context);
Subcommand addSample(CLI::App& parent, const Context& context);
Subcommand addEvaluate(CLI::App& parent, const Context& context);
Subcommand addCertify(CLI::App& parent, const Context& context);
Subcommand addCertifyTrack(CLI::App& parent, const Context& context);
Subcommand addDataset(CLI::App& parent, const Context& context);
Subcommand addTrain(CLI::App& parent, const Context& context);
Subcommand addCalibrate(CLI::App& parent, const Context& context);
Subcommand addPlan(CLI::App& parent, const Context& context);
Subcommand addModels(CLI::App& parent, const Context& context);
Subcommand addQualify(CLI::App& parent, const Context& context);
Subcommand addScene(CLI::App& parent, const Context& context);
Subcommand addSweep(CLI::App& parent, const Context& context);

/// The traffic generator's options (obspace scene and sweep), bound to c (cmd_scene.cpp).
void addTrafficOptions(CLI::App& app, experiments::TrafficConfig& c);

/// Every subcommand's registration function, in the order --help lists them.
using AddFn = Subcommand (*)(CLI::App&, const Context&);
inline constexpr AddFn kSubcommands[] = {addGenerate, addCompare, addExample,      addSample,
                                         addEvaluate, addCertify, addCertifyTrack, addDataset,
                                         addTrain,    addQualify, addCalibrate,    addPlan,
                                         addScene,    addSweep,   addModels};

/// Process-wide settings of the app (never made by the libraries): OMPL's console messages to
/// stderr (warnings and errors). Subcommands that run LibTorch also call configureTorch.
void configureProcess();

/// The folders the app looks for model names in first: OBSPACE_MODEL_DIR's, if set (the one
/// environment variable of the model lookup, read by the app, never by the libraries).
std::vector<std::filesystem::path> modelDirs();

/// What the app passes down in every config (runtime.hpp), built at the first call: a registry
/// of the classical generators and nn (model folders: modelDirs()), and worker threads that
/// each run LibTorch on one thread (TorchProcess::workerStart).
const Runtime& appRuntime();

/// LibTorch on `threads` threads on the calling thread, and glibc's allocator tuned for it
/// (TorchProcess): what a subcommand that runs nn calls first.
void configureTorch(int threads);

/// If the first argument is a word that names no subcommand, says so on stderr and returns true.
bool unknownSubcommand(const CLI::App& app, int argc, char** argv);

/// Runs the parsed subcommand, turning InvalidInput into exit code 2 and other errors into 3.
int runParsed(const std::vector<Subcommand>& subcommands);

}  // namespace obspace::cli
