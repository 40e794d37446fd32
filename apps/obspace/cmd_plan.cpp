// obspace plan: a scene end to end (spaces from every method, plans, Box2D flights).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <obspace/experiments/planners.hpp>
#include <obspace/experiments/report.hpp>
#include <obspace/experiments/risk.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "common.hpp"
#include "html.hpp"
#include "plot.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

struct PlanArgs {
  experiments::PlanOptions options;
  GeneratorFlags flags;
  std::string scene, json, markdown, png, html, ompl_log;
  std::string methods = joinList(experiments::PlanOptions{}.methods);
  std::vector<std::string> certificates;        ///< --certificate files
  std::vector<std::string> track_certificates;  ///< --track-certificate files
  double risk = 0.0;                            ///< --risk: the scene's budget instead
  std::string planner;                          ///< --planner: overrides the scene's
  std::uint64_t iterations = 0;                 ///< --iterations: overrides the scene's budget
  double seconds = 0.0;                         ///< --time: overrides the scene's budget
  bool closed_loop = false;  ///< --closed-loop: the default sensor when the scene has none
};

// Open loop against closed loop, per method: flown arrival, losses, replans and their latency.
std::string closedLoopMarkdown(const experiments::PlanReport& r) {
  std::ostringstream s;
  char buf[512];
  s << "\nClosed loop: flown arrival (until within the goal tolerance) and losses per flight; "
       "replan latency is wall clock on this machine.\n\n"
    << "| method | flown arrival [s] | vs open loop | losses/flights | LOS 95% upper | "
       "replans/flight | adopted/flight | triggered | stuck | replan ms p50 / p99 / max | "
       "coverage |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const experiments::MethodResult& m : r.rows) {
    const bool closed = m.method.ends_with("+cl");
    const experiments::MethodResult* open = nullptr;
    for (const experiments::MethodResult& o : r.rows) {
      if (closed && o.method + "+cl" == m.method)
        open = &o;
    }
    const double ratio = open && open->flown_arrival_mean > 0.0
                             ? m.flown_arrival_mean / open->flown_arrival_mean
                             : 0.0;
    std::snprintf(
        buf, sizeof buf, "| %s | %.1f | %s | %llu/%llu | %.4f | %s | %s | %s | %s | %s | %s |\n",
        m.method.c_str(), m.flown_arrival_mean,
        ratio > 0.0 ? (std::to_string(ratio).substr(0, 5) + "x").c_str() : "-",
        static_cast<unsigned long long>(m.losses), static_cast<unsigned long long>(m.flights),
        m.los_upper95, closed ? std::to_string(m.replans_mean).substr(0, 5).c_str() : "-",
        closed ? std::to_string(m.adopted_mean).substr(0, 5).c_str() : "-",
        closed ? std::to_string(m.triggered).c_str() : "-",
        closed ? std::to_string(m.stuck).c_str() : "-",
        closed ? (std::to_string(std::lround(m.replan_ms_p50)) + " / " +
                  std::to_string(std::lround(m.replan_ms_p99)) + " / " +
                  std::to_string(std::lround(m.replan_ms_max)))
                     .c_str()
               : "-",
        closed && m.coverage_checked > 0 ? std::to_string(m.coverage).substr(0, 5).c_str() : "-");
    s << buf;
  }
  return s.str();
}

std::string versusText(double value, double base, bool have) {
  if (!have || base <= 0.0)
    return "-";
  char out[32];
  std::snprintf(out, sizeof out, "%.3fx", value / base);
  return out;
}

std::string fixedText(bool have, const char* format, double v) {
  if (!have || !std::isfinite(v))
    return "n/a";
  char out[64];
  std::snprintf(out, sizeof out, format, v);
  return out;
}

// A method's row of the plan table (bb: the solved bb row, if any).
std::string planRow(const experiments::MethodResult& m, const experiments::MethodResult* bb) {
  const bool solved = m.solved > 0, flown = m.flights > 0;
  const bool have = bb != nullptr && solved;
  const std::string vs_len = versusText(m.path_length_mean, bb ? bb->path_length_mean : 0.0, have);
  const std::string vs_arr =
      versusText(m.arrival_time_mean, bb ? bb->arrival_time_mean : 0.0, have);
  const std::string length = solved ? fixedText(true, "%.1f", m.path_length_mean) + " ± " +
                                          fixedText(true, "%.1f", m.path_length_std)
                                    : "n/a";
  const std::string arrival = solved ? fixedText(true, "%.1f", m.arrival_time_mean) + " ± " +
                                           fixedText(true, "%.1f", m.arrival_time_std)
                                     : "n/a";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "| %s | %d/%d | %s | %s | %s | %s | %.1f | %.3g | %d | %llu | %s | %s | %s | %s "
                "| %.4g |\n",
                m.method.c_str(), m.solved, m.runs, length.c_str(), vs_len.c_str(), arrival.c_str(),
                vs_arr.c_str(), m.plan_ms_mean, m.checks_per_second, m.not_flyable,
                static_cast<unsigned long long>(m.flights),
                fixedText(flown, "%.4f", m.los_rate).c_str(),
                fixedText(flown, "%.4f", m.los_upper95).c_str(),
                fixedText(flown, "%.2f", m.max_tracking_error).c_str(),
                fixedText(flown, "%.2f", m.min_distance).c_str(), m.space_area_mean);
  return buf;
}

// The notes under the table on a method's row: why it could not run, unflyable plans, runs
// stopped by the safety limit.
std::string rowNotes(const experiments::MethodResult& m) {
  std::string notes;
  char buf[512];
  if (!m.reason.empty())
    notes += "- " + m.method + ": " + m.reason + "\n";
  if (m.not_flyable > 0) {
    std::snprintf(buf, sizeof buf,
                  "- %s: %d solved plan(s) not flyable (largest tracking error %.1f m)\n",
                  m.method.c_str(), m.not_flyable, m.unflyable_tracking_error);
    notes += buf;
  }
  if (m.time_limited > 0) {
    std::snprintf(buf, sizeof buf,
                  "- %s: %d run(s) stopped at the %.0f s safety limit before their iteration "
                  "budget: this row depends on the machine\n",
                  m.method.c_str(), m.time_limited, experiments::kIterationTimeLimit);
    notes += buf;
  }
  return notes;
}

std::string reportMarkdown(const experiments::PlanReport& r, const nlohmann::json& prov) {
  std::ostringstream s;
  s << "Scene `" << r.scene.name << "`: alpha = " << r.scene.alpha << ", planner "
    << r.scene.planner << " (" << experiments::budgetText(r.scene) << " per run), "
    << (r.moving ? "space-time" : "planar") << ", "
    << (r.scene.fixedWing() ? "fixed-wing ego (Dubins)" : "holonomic ego") << ".\n\n";
  s << "| method | solved | flown length [m] | vs bb | arrival [s] | vs bb | plan [ms] | "
       "checks/s | not flyable | flights | LOS rate | LOS 95% upper | max tracking [m] | "
       "min dist [m] | space area [m^2] |\n";
  s << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const experiments::MethodResult* bb = nullptr;
  for (const auto& m : r.rows) {
    if (m.method == "bb" && m.solved > 0)
      bb = &m;
  }
  std::string reasons;
  for (const auto& m : r.rows) {
    s << planRow(m, bb);
    reasons += rowNotes(m);
  }
  if (r.scene.closedLoop())
    s << closedLoopMarkdown(r);
  if (r.scene.spaces.cull == experiments::Cull::reachable) {
    for (const experiments::MethodResult& m : r.rows)
      reasons += "- " + m.method + ": " + std::to_string(m.culled) + " of " +
                 std::to_string(m.slices) +
                 " obstacle slices culled by the reachable region (not generated; the mean "
                 "space is over the others)\n";
  }
  if (!reasons.empty())
    s << "\n" << reasons;
  s << "\n_" << provenanceFooter(prov) << "_\n";
  return s.str();
}

// The scene the command line asks for: the file with its certificates and overrides.
experiments::Scene commandScene(const PlanArgs& args) {
  experiments::Scene scene = experiments::loadScene(args.scene, appRuntime().generators);
  for (const std::string& cert : args.certificates)
    experiments::applyCertificate(scene, cert);
  for (const std::string& cert : args.track_certificates)
    experiments::applyTrackCertificate(scene, experiments::loadTrackCertificate(cert));
  if (args.risk > 0.0)
    scene.risk = args.risk;
  if (args.closed_loop && !scene.closedLoop()) {
    scene.sensor = experiments::SensorConfig{};
    if (const std::string error = experiments::closedLoopMismatch(scene); !error.empty())
      throw InvalidInput("--closed-loop: " + error);
  }
  if (!args.planner.empty()) {
    if (const std::string error = experiments::unknownPlannerMessage(args.planner); !error.empty())
      throw InvalidInput("--planner: " + error);
    scene.planner = args.planner;
    if (const std::string error = experiments::plannerMismatch(scene); !error.empty())
      throw InvalidInput("--planner: " + error);
  }
  if (args.iterations > 0 && args.seconds > 0.0)
    throw InvalidInput("--iterations and --time: give one planner budget");
  if (args.iterations > 0) {
    scene.plan_iterations = args.iterations;
  } else if (args.seconds > 0.0) {
    scene.plan_iterations = 0;
    scene.plan_time = args.seconds;
  }
  return scene;
}

experiments::PlanOptions commandOptions(const PlanArgs& args, const CLI::App& app) {
  experiments::PlanOptions opt = args.options;
  opt.methods = splitList(args.methods, "--methods");
  const std::vector<MethodOptions> options = routeOptions(args.flags, opt.methods);
  for (std::size_t k = 0; k < opt.methods.size(); ++k)
    opt.options[opt.methods[k]] = options[k];
  opt.progress = [](const std::string& line) { progressLine(line); };
  opt.sharding = shardingOf(app, opt.sharding);
  opt.worker_start = appRuntime().worker_start;
  opt.flown_tracks = !args.html.empty();
  return opt;
}

int runPlan(const PlanArgs& args, const CLI::App& app, const Context& context) {
  const experiments::Scene scene = commandScene(args);
  // Spaces are built one at a time: one LibTorch thread, and nn's spaces do not depend on the
  // machine's core count or on how mpirun binds the ranks.
  configureTorch(1);
  const experiments::PlanOptions opt = commandOptions(args, app);
  const experiments::PlanReport report = experiments::runScene(scene, opt);
  if (!writesOutputs())
    return 0;  // rank 0 has every run and writes
  std::vector<Identity> every;
  const std::vector<Identity> identities = experiments::methodIdentities(scene, opt, &every);
  const nlohmann::json prov = provenance(context, {{"seed", opt.seed}}, every);
  const experiments::ReportInputs inputs{opt.methods, args.certificates, args.track_certificates,
                                         opt.seed};
  const nlohmann::json json =
      nlohmann::json::parse(experiments::planReportJson(report, inputs, identities, prov.dump()));
  if (!args.json.empty())
    writeJson(args.json, json);
  const std::string md = reportMarkdown(report, prov);
  if (!args.markdown.empty())
    writeText(args.markdown, md);
  if (!args.ompl_log.empty())
    writeText(args.ompl_log, report.ompl_log);
  if (!args.png.empty())
    drawPlanPicture(args.png, report, provenanceFooter(prov));
  if (!args.html.empty())
    writePlanHtml(args.html, report, provenanceFooter(prov));
  if (args.json != "-" && args.markdown != "-")
    std::cout << md;
  return 0;
}

}  // namespace

Subcommand addPlan(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<PlanArgs>();
  experiments::PlanOptions& o = a->options;
  CLI::App* sub = parent.add_subcommand(
      "plan", "plan a scene with every method's obstacle spaces and fly the plans in Box2D");
  sub->add_option("--scene", a->scene, "scene file (YAML, see docs/planning.md)")->required();
  sub->add_option("--planner", a->planner,
                  "planner instead of the scene's planner.name (RRT, RRTConnect, RRTstar, "
                  "STRRTstar)");
  sub->add_option("--methods", a->methods, "comma-separated generators")->capture_default_str();
  sub->add_option("--iterations", a->iterations,
                  "planner budget per run in iterations, the same on every machine, instead of "
                  "the scene's planner.iterations or planner.time")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000000}));
  sub->add_option("--time", a->seconds,
                  "planner budget per run in seconds of wall clock (results then depend on the "
                  "machine) instead of the scene's")
      ->check(CLI::Range(1e-3, 600.0));
  sub->add_option("--certificate", a->certificates,
                  "scale a method's spaces by this certificate (obspace certify) for every "
                  "obstacle of its family; repeatable");
  sub->add_option("--track-certificate", a->track_certificates,
                  "a track certificate (obspace certify-track) for every obstacle of its family "
                  "and its method; repeatable");
  sub->add_option("--risk", a->risk,
                  "flight-level risk budget D instead of the scene's risk: every method plans "
                  "with levels a_i, sum of (1 - a_i) <= D, uniform and allocated (rows METHOD and "
                  "METHOD+alloc)")
      ->check(CLI::Range(1e-9, 0.999999));
  sub->add_flag("--closed-loop", a->closed_loop,
                "also fly every plan closed loop (rows METHOD+cl): observe, predict and replan "
                "in flight; the scene's sensor and replan keys, or their defaults "
                "(docs/planning.md, \"Closed loop\")");
  sub->add_option("--repetitions", o.repetitions, "planning runs per method (0: the scene's)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  sub->add_option("--episodes", o.episodes, "flights per solved plan (-1: the scene's)")
      ->capture_default_str()
      ->check(CLI::Range(-1, 10000000));
  sub->add_option("--seed", o.seed, "seed of the visible samples, planner and flights")
      ->capture_default_str();
  addThreadsOption(*sub, o.threads, "flight threads");
  sub->add_option("--json", a->json, "write the results as JSON to FILE ('-': stdout)");
  sub->add_option("--markdown", a->markdown, "write the table as Markdown to FILE ('-': stdout)");
  sub->add_option("--png", a->png, "draw the scene, spaces and paths to FILE.png or FILE.svg");
  sub->add_option("--html", a->html,
                  "write a self-contained HTML viewer to FILE: every method's plans, spaces and "
                  "flown tracks with a time slider and a play button");
  sub->add_option("--ompl-log", a->ompl_log, "write OMPL's benchmark log (for Planner Arena)");
  addGeneratorFlags(*sub, a->flags, NnFlags::kPrefixed);
  return {sub, [a, sub, context] { return runPlan(*a, *sub, context); }};
}

}  // namespace obspace::cli
