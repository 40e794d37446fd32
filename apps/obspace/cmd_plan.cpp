// obspace plan: a scene end to end (spaces from every method, plans, Box2D flights).

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <obspace/experiments/planners.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "common.hpp"
#include "plot.hpp"
#include "processes.hpp"

namespace obspace::cli {
namespace {

struct PlanArgs {
  planning::PlanOptions options;
  std::string scene, json, markdown, png, ompl_log, command;
  std::string methods = joinList(planning::PlanOptions{}.methods);
  std::vector<std::string> certificates;  ///< --certificate files
  std::string planner;                    ///< --planner: overrides the scene's
};

nlohmann::json reportJson(const planning::PlanReport& r, const PlanArgs& args) {
  nlohmann::json rows = nlohmann::json::array();
  for (const planning::MethodResult& m : r.rows) {
    rows.push_back({{"method", m.method},
                    {"runs", m.runs},
                    {"solved", m.runs > 0 ? static_cast<double>(m.solved) / m.runs : 0.0},
                    {"solved_runs", m.solved},
                    {"path_length_mean", m.path_length_mean},
                    {"path_length_std", m.path_length_std},
                    {"arrival_time_mean", m.arrival_time_mean},
                    {"arrival_time_std", m.arrival_time_std},
                    {"not_flyable", m.not_flyable},
                    {"plan_ms_mean", m.plan_ms_mean},
                    {"validity_checks_per_s", m.checks_per_second},
                    {"motion_checks_per_s", m.motion_checks_per_second},
                    {"flights", m.flights},
                    {"losses", m.losses},
                    {"los_rate", m.los_rate},
                    {"los_upper95", m.los_upper95},
                    {"min_distance_m", m.min_distance},
                    {"max_tracking_error_m", m.max_tracking_error},
                    {"space_area_mean_m2", m.space_area_mean}});
  }
  return {{"scene", r.scene.name},
          {"scene_file", r.scene.path},
          {"certificates", args.certificates},
          {"alpha", r.scene.alpha},
          {"space_time", r.moving},
          {"ego_model", r.scene.fixedWing() ? "fixed_wing" : "holonomic"},
          {"planner", r.scene.planner},
          {"plan_time_s", r.scene.plan_time},
          {"seed", args.options.seed},
          {"command", args.command},
          {"rows", rows}};
}

std::string reportMarkdown(const planning::PlanReport& r) {
  std::ostringstream s;
  char buf[512];
  s << "Scene `" << r.scene.name << "`: alpha = " << r.scene.alpha << ", planner "
    << r.scene.planner << " (" << r.scene.plan_time << " s), "
    << (r.moving ? "space-time" : "planar") << ", "
    << (r.scene.fixedWing() ? "fixed-wing ego (Dubins)" : "holonomic ego") << ".\n\n";
  s << "| method | solved | flown length [m] | vs bb | arrival [s] | vs bb | plan [ms] | "
       "checks/s | not flyable | flights | LOS rate | LOS 95% upper | max tracking [m] | "
       "min dist [m] | space area [m^2] |\n";
  s << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const planning::MethodResult* bb = nullptr;
  for (const auto& m : r.rows) {
    if (m.method == "bb" && m.solved > 0)
      bb = &m;
  }
  auto versus = [&](double value, double base, bool have) {
    if (!have || base <= 0.0)
      return std::string("-");
    char out[32];
    std::snprintf(out, sizeof out, "%.3fx", value / base);
    return std::string(out);
  };
  for (const auto& m : r.rows) {
    const bool have = bb != nullptr && m.solved > 0;
    const std::string vs_len = versus(m.path_length_mean, bb ? bb->path_length_mean : 0.0, have);
    const std::string vs_arr = versus(m.arrival_time_mean, bb ? bb->arrival_time_mean : 0.0, have);
    std::snprintf(buf, sizeof buf,
                  "| %s | %d/%d | %.1f ± %.1f | %s | %.1f ± %.1f | %s | %.1f | %.3g | %d | %llu | "
                  "%.4f | %.4f | %.2f | %.2f | %.4g |\n",
                  m.method.c_str(), m.solved, m.runs, m.path_length_mean, m.path_length_std,
                  vs_len.c_str(), m.arrival_time_mean, m.arrival_time_std, vs_arr.c_str(),
                  m.plan_ms_mean, m.checks_per_second, m.not_flyable,
                  static_cast<unsigned long long>(m.flights), m.los_rate, m.los_upper95,
                  m.max_tracking_error, m.min_distance, m.space_area_mean);
    s << buf;
  }
  return s.str();
}

int runPlan(const PlanArgs& args, const CLI::App& app) {
  planning::Scene scene = planning::loadScene(args.scene);
  for (const std::string& cert : args.certificates)
    planning::applyCertificate(scene, cert);
  if (!args.planner.empty()) {
    if (const std::string error = planning::unknownPlannerMessage(args.planner); !error.empty())
      throw InvalidInput("--planner: " + error);
    scene.planner = args.planner;
    if (const std::string error = planning::plannerMismatch(scene); !error.empty())
      throw InvalidInput("--planner: " + error);
  }
  // Spaces are built one at a time: one LibTorch thread, and nn's spaces do not depend on the
  // machine's core count or on how mpirun binds the ranks.
  configureTorchRuntime(1);
  planning::PlanOptions opt = args.options;
  opt.methods = splitList(args.methods, "--methods");
  opt.progress = [](const std::string& line) { progressLine(line); };
  opt.sharding = shardingOf(app, opt.sharding);
  const planning::PlanReport report = planning::runScene(scene, opt);
  if (!writesOutputs())
    return 0;  // rank 0 has every run and writes
  const nlohmann::json json = reportJson(report, args);
  if (!args.json.empty())
    writeJson(args.json, json);
  const std::string md = reportMarkdown(report);
  if (!args.markdown.empty())
    writeText(args.markdown, md);
  if (!args.ompl_log.empty())
    writeText(args.ompl_log, report.ompl_log);
  if (!args.png.empty())
    drawPlanPicture(args.png, report);
  if (args.json != "-" && args.markdown != "-")
    std::cout << md;
  return 0;
}

}  // namespace

Subcommand addPlan(CLI::App& parent, const Context& context) {
  auto a = std::make_shared<PlanArgs>();
  a->command = context.command;
  planning::PlanOptions& o = a->options;
  CLI::App* sub = parent.add_subcommand(
      "plan", "plan a scene with every method's obstacle spaces and fly the plans in Box2D");
  sub->add_option("--scene", a->scene, "scene file (YAML, see docs/planning.md)")->required();
  sub->add_option("--planner", a->planner,
                  "planner instead of the scene's planner.name (RRT, RRTConnect, RRTstar, "
                  "STRRTstar)");
  sub->add_option("--methods", a->methods, "comma-separated generators")->capture_default_str();
  sub->add_option("--certificate", a->certificates,
                  "scale a method's spaces by this certificate (obspace certify) for every "
                  "obstacle of its family; repeatable");
  sub->add_option("--repetitions", o.repetitions, "planning runs per method (0: the scene's)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  sub->add_option("--episodes", o.episodes, "flights per solved plan (-1: the scene's)")
      ->capture_default_str()
      ->check(CLI::Range(-1, 10000000));
  sub->add_option("--seed", o.seed, "seed of the visible samples, planner and flights")
      ->capture_default_str();
  sub->add_option("--threads", o.threads, "flight threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  sub->add_option("--json", a->json, "write the results as JSON to FILE ('-': stdout)");
  sub->add_option("--markdown", a->markdown, "write the table as Markdown to FILE ('-': stdout)");
  sub->add_option("--png", a->png, "draw the scene, spaces and paths to FILE.png or FILE.svg");
  sub->add_option("--ompl-log", a->ompl_log, "write OMPL's benchmark log (for Planner Arena)");
  return {sub, [a, sub] { return runPlan(*a, *sub); }};
}

}  // namespace obspace::cli
