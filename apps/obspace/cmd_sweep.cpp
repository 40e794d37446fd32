// obspace sweep: plans scenes first..last of a scene generator (today: traffic) with every method
// and writes one table: per scene the solved runs and arrival ratio to bb, over the scenes the
// pooled solve rate, the mean, worst and 95% interval of the ratio, and loss of separation.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include <obspace/experiments/risk.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/experiments/traffic.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "common.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

struct SweepArgs {
  experiments::TrafficConfig traffic;
  bool is_traffic = false;
  std::string scenes = "1-20";
  std::string methods = "nn,bb";
  std::uint64_t seed = 1;
  int threads = 0;
  std::string json, markdown;
  double risk = 0.0;      ///< --risk: every scene's flight-level budget
  std::string track_dir;  ///< --track-certificates: a directory of *.track.json
};

// Every track certificate of the directory, in file-name order.
std::vector<experiments::TrackCertificate> trackCertificates(const std::string& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw InvalidInput("--track-certificates: " + dir + ": not a directory");
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 11 && name.substr(name.size() - 11) == ".track.json")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw InvalidInput("--track-certificates: " + dir + ": no *.track.json file");
  std::vector<experiments::TrackCertificate> out;
  for (const auto& f : files)
    out.push_back(experiments::loadTrackCertificate(f));
  return out;
}

std::pair<std::uint64_t, std::uint64_t> sceneRange(const std::string& text) {
  const std::size_t dash = text.find('-');
  try {
    const std::uint64_t first = std::stoull(text.substr(0, dash));
    const std::uint64_t last =
        dash == std::string::npos ? first : std::stoull(text.substr(dash + 1));
    if (first >= 1 && last >= first && last - first < 10000 && text[0] != '-')
      return {first, last};
  } catch (const std::exception&) {
  }
  throw InvalidInput(
      "--scenes: give FIRST-LAST with 1 <= FIRST <= LAST (at most 10000 scenes), got '" + text +
      "'");
}

nlohmann::json orNull(bool have, double v) {
  return have && std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json trafficJson(const experiments::TrafficConfig& c) {
  return {{"aircraft", c.aircraft}, {"departures", c.departures}, {"fixed_wing", c.fixed_wing},
          {"window_s", c.window},   {"corridor_m", c.corridor},   {"skew_rad", c.skew},
          {"visible", c.visible},   {"iterations", c.iterations}, {"repetitions", c.repetitions},
          {"episodes", c.episodes}};
}

std::string ratioText(const experiments::SweepMethod& m) {
  if (m.ratio_scenes == 0)
    return "n/a | n/a | n/a";
  char b[160];
  std::snprintf(b, sizeof b, "%.3fx | [%.3f, %.3f] | %.3fx (scene %llu)", m.ratio_mean, m.ratio_lo,
                m.ratio_hi, m.ratio_worst, static_cast<unsigned long long>(m.worst_ratio_scene));
  return b;
}

std::string sweepMarkdown(const std::vector<std::uint64_t>& numbers,
                          const std::vector<std::vector<experiments::MethodResult>>& rows,
                          const std::vector<experiments::SweepMethod>& summary,
                          const experiments::TrafficConfig& c, const nlohmann::json& prov) {
  std::ostringstream s;
  s << "Traffic sweep, scenes " << numbers.front() << "-" << numbers.back() << ": " << c.aircraft
    << " aircraft, " << c.departures << " departure(s), "
    << (c.fixed_wing ? "fixed-wing" : "holonomic") << " ego, STRRTstar " << c.iterations
    << " iterations, " << c.repetitions << " runs and " << c.episodes
    << " flights per plan.\n\n| scene |";
  const std::size_t ref = [&] {
    for (std::size_t m = 0; m < summary.size(); ++m)
      if (summary[m].method == "bb")
        return m;
    return std::size_t{0};
  }();
  for (const auto& m : summary)
    s << " " << m.method << " solved |";
  for (const auto& m : summary)
    if (m.method != "bb")
      s << " " << m.method << " / bb arrival |";
  s << "\n|---|";
  for (std::size_t k = 0; k < summary.size() * 2 - 1; ++k)
    s << "---|";
  s << "\n";
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    s << "| " << numbers[i] << " |";
    for (const auto& r : rows[i])
      s << " " << r.solved << "/" << r.runs << " |";
    for (std::size_t m = 0; m < rows[i].size(); ++m) {
      if (m == ref)
        continue;
      const auto &r = rows[i][m], &b = rows[i][ref];
      char v[32] = "n/a";
      if (r.solved > 0 && b.solved > 0)
        std::snprintf(v, sizeof v, "%.3fx", r.arrival_time_mean / b.arrival_time_mean);
      s << " " << v << " |";
    }
    s << "\n";
  }
  s << "\n| method | solved (pooled) | most fewer than bb in a scene | scenes both solved | "
       "arrival vs bb, mean | 95% interval | worst | flights | LOS | LOS 95% upper | not flyable "
       "|\n"
       "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : summary) {
    char b[96];
    std::snprintf(b, sizeof b, "%.4f", m.los_upper95);
    s << "| " << m.method << " | " << m.solved << "/" << m.runs << " | " << m.worst_solve_deficit
      << " | " << m.ratio_scenes << " | " << ratioText(m) << " | " << m.flights << " | " << m.losses
      << " | " << (m.flights > 0 ? b : "n/a") << " | " << m.not_flyable << " |\n";
  }
  s << "\n_" << provenanceFooter(prov) << "_\n";
  return s.str();
}

// A sweep's per-scene row as JSON (risk sweeps add their allocation).
nlohmann::json sceneRowJson(const experiments::MethodResult& r) {
  nlohmann::json row = {
      {"method", r.method},
      {"runs", r.runs},
      {"solved_runs", r.solved},
      {"reason", r.reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.reason)},
      {"arrival_time_mean", orNull(r.solved > 0, r.arrival_time_mean)},
      {"flights", r.flights},
      {"losses", r.losses},
      {"not_flyable", r.not_flyable}};
  if (!r.allocation.empty()) {  // risk sweeps only
    row["allocation"] = r.allocation;
    row["levels"] = r.levels;
    row["risk_spent"] = r.risk_spent;
    row["allocation_arrivals"] = r.allocation_arrivals;
  }
  return row;
}

nlohmann::json summaryJson(const std::vector<experiments::SweepMethod>& summary) {
  nlohmann::json sj = nlohmann::json::array();
  for (const auto& m : summary) {
    const bool have = m.ratio_scenes > 0;
    sj.push_back({{"method", m.method},
                  {"runs", m.runs},
                  {"solved_runs", m.solved},
                  {"worst_solve_deficit_vs_bb", m.worst_solve_deficit},
                  {"worst_solve_deficit_scene",
                   orNull(m.worst_solve_deficit > 0, double(m.worst_solve_scene))},
                  {"ratio_scenes", m.ratio_scenes},
                  {"arrival_ratio_mean", orNull(have, m.ratio_mean)},
                  {"arrival_ratio_ci95",
                   have ? nlohmann::json{m.ratio_lo, m.ratio_hi} : nlohmann::json(nullptr)},
                  {"arrival_ratio_worst", orNull(have, m.ratio_worst)},
                  {"arrival_ratio_worst_scene", orNull(have, double(m.worst_ratio_scene))},
                  {"flights", m.flights},
                  {"losses", m.losses},
                  {"los_upper95", orNull(m.flights > 0, m.los_upper95)},
                  {"not_flyable", m.not_flyable}});
  }
  return sj;
}

// Traffic scene k as the generator makes it, with its obstacles built once and, for a risk
// sweep, the track certificates of its families and methods applied.
experiments::Scene sweepScene(const SweepArgs& a, std::uint64_t k,
                              const std::vector<std::string>& methods,
                              const std::vector<experiments::TrackCertificate>& tracks) {
  const experiments::TrafficScene traffic = experiments::makeTrafficScene(a.traffic, k);
  experiments::Scene scene = experiments::parseScene(
      traffic.yaml, "traffic scene " + std::to_string(k), appRuntime().generators);
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i)
    scene.obstacles[i].built = traffic.instances.at(i);  // built once, by the generator
  experiments::buildSceneObstacles(scene);
  if (a.risk > 0.0) {
    scene.risk = a.risk;
    for (const experiments::TrackCertificate& c : tracks) {
      const bool has = std::any_of(scene.obstacles.begin(), scene.obstacles.end(),
                                   [&](const auto& o) { return o.family == c.family; });
      if (has && std::count(methods.begin(), methods.end(), c.method()) > 0)
        experiments::applyTrackCertificate(scene, c);
    }
  }
  return scene;
}

// What a sweep collects over its scenes.
struct SweepTable {
  std::vector<std::uint64_t> numbers;
  std::vector<std::vector<experiments::MethodResult>> rows;
  std::vector<Identity> identities;
  nlohmann::json scenes = nlohmann::json::array();
};

experiments::PlanOptions sweepOptions(const SweepArgs& a) {
  experiments::PlanOptions opt;
  opt.methods = splitList(a.methods, "--methods");
  opt.seed = a.seed;
  opt.threads = a.threads;
  opt.worker_start = appRuntime().worker_start;
  opt.progress = [](const std::string& line) { progressLine(line); };
  return opt;
}

// The sweep's JSON and Markdown (and the Markdown on stdout unless an output is stdout).
void writeSweep(const SweepArgs& a, const Context& context, const SweepTable& t,
                const std::vector<std::string>& methods) {
  const std::vector<experiments::SweepMethod> summary =
      experiments::summariseSweep(t.rows, t.numbers);
  // Risk sweeps also compare every row with uniform nn (allocated nn's first target).
  const bool vs_nn = a.risk > 0.0 && std::count(methods.begin(), methods.end(), "nn") > 0;
  const nlohmann::json prov = provenance(context, {{"seed", a.seed}}, t.identities);
  nlohmann::json json = {{"generator", {{"traffic", trafficJson(a.traffic)}}},
                         {"scenes_range", {t.numbers.front(), t.numbers.back()}},
                         {"methods", methods},
                         {"reference", "bb"},
                         {"seed", a.seed},
                         {"scenes", t.scenes},
                         {"summary", summaryJson(summary)},
                         {"provenance", prov}};
  if (a.risk > 0.0) {  // risk sweeps only (others' JSON is as before)
    json["risk"] = a.risk;
    json["summary_vs_nn"] = vs_nn
                                ? summaryJson(experiments::summariseSweep(t.rows, t.numbers, "nn"))
                                : nlohmann::json(nullptr);
  }
  if (!a.json.empty())
    writeJson(a.json, json);
  const std::string md = sweepMarkdown(t.numbers, t.rows, summary, a.traffic, prov);
  if (!a.markdown.empty())
    writeText(a.markdown, md);
  if (a.json != "-" && a.markdown != "-")
    std::cout << md;
}

int runSweep(const SweepArgs& a, const Context& context) {
  if (!a.is_traffic)
    throw InvalidInput("sweep: say which scene generator (--traffic)");
  const auto [first, last] = sceneRange(a.scenes);
  configureTorch(1);
  const experiments::PlanOptions opt = sweepOptions(a);
  if ((a.risk > 0.0) != !a.track_dir.empty())
    throw InvalidInput("sweep: --risk and --track-certificates go together");
  const std::vector<experiments::TrackCertificate> tracks =
      a.track_dir.empty() ? std::vector<experiments::TrackCertificate>{}
                          : trackCertificates(a.track_dir);
  SweepTable t;
  for (std::uint64_t k = first; k <= last; ++k) {
    progressLine("sweep: traffic scene " + std::to_string(k) + " (" +
                 std::to_string(k - first + 1) + "/" + std::to_string(last - first + 1) + ")");
    const experiments::Scene scene = sweepScene(a, k, opt.methods, tracks);
    experiments::SceneGenerators generators(scene.registry());
    for (const std::string& method : opt.methods)
      for (const experiments::SceneObstacle& o : scene.obstacles)
        t.identities.push_back(generators.at(method, o).identity());
    experiments::PlanReport report = experiments::runScene(scene, opt);
    nlohmann::json js = nlohmann::json::array();
    for (const experiments::MethodResult& r : report.rows)
      js.push_back(sceneRowJson(r));
    t.scenes.push_back({{"number", k}, {"name", scene.name}, {"rows", js}});
    for (experiments::MethodResult& r : report.rows)
      r.paths.clear();
    t.numbers.push_back(k);
    t.rows.push_back(std::move(report.rows));
  }
  if (writesOutputs())
    writeSweep(a, context, t, opt.methods);
  return 0;
}

}  // namespace

Subcommand addSweep(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* sub = parent.add_subcommand(
      "sweep", "plan scenes FIRST-LAST of a scene generator (--traffic) and tabulate them");
  sub->add_flag("--traffic", a->is_traffic,
                "the traffic scene generator (obspace scene --traffic)");
  sub->add_option("--scenes", a->scenes, "scene numbers FIRST-LAST")->capture_default_str();
  sub->add_option("--methods", a->methods, "comma-separated generators (bb among them)")
      ->capture_default_str();
  sub->add_option("--seed", a->seed, "seed of the visible samples, planner and flights")
      ->capture_default_str();
  addThreadsOption(*sub, a->threads, "flight threads");
  sub->add_option("--json", a->json, "write the sweep as JSON to FILE ('-': stdout)");
  sub->add_option("--markdown", a->markdown, "write the tables as Markdown to FILE ('-': stdout)");
  sub->add_option("--risk", a->risk,
                  "flight-level risk budget D of every scene (with --track-certificates): rows "
                  "METHOD (uniform levels) and METHOD+alloc (allocated)")
      ->check(CLI::Range(1e-9, 0.999999));
  sub->add_option("--track-certificates", a->track_dir,
                  "directory of track certificates (obspace certify-track), applied to every "
                  "obstacle of their family and method");
  addTrafficOptions(*sub, a->traffic);
  return {sub, [a, context] { return runSweep(*a, context); }};
}

}  // namespace obspace::cli
