#include <obspace/experiments/report.hpp>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include <obspace/experiments/scene.hpp>
#include <obspace/scenarios/records.hpp>

namespace obspace::experiments {
namespace {

nlohmann::json identityObject(const Identity& identity) {
  return nlohmann::json::parse(scenarios::identityJson(identity));
}

// The planner budget as the JSON says it: {"iterations": N} or {"seconds": S}.
nlohmann::json budgetJson(const Scene& s) {
  if (s.plan_iterations > 0)
    return {{"iterations", s.plan_iterations}};
  return {{"seconds", s.plan_time}};
}

// A number, or null when the row has nothing to measure it on (never 0 in its place).
nlohmann::json valueOrNull(bool have, double value) {
  return have && std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json rowJson(const MethodResult& m, const Identity& identity) {
  const bool solved = m.solved > 0, flown = m.flights > 0;
  nlohmann::json j = {
      {"method", m.method},
      {"identity", identityObject(identity)},
      {"runs", m.runs},
      {"solved", m.runs > 0 ? static_cast<double>(m.solved) / m.runs : 0.0},
      {"solved_runs", m.solved},
      {"reason", m.reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.reason)},
      {"path_length_mean", valueOrNull(solved, m.path_length_mean)},
      {"path_length_std", valueOrNull(solved, m.path_length_std)},
      {"arrival_time_mean", valueOrNull(solved, m.arrival_time_mean)},
      {"arrival_time_std", valueOrNull(solved, m.arrival_time_std)},
      {"not_flyable", m.not_flyable},
      {"not_flyable_max_tracking_error_m",
       valueOrNull(m.not_flyable > 0, m.unflyable_tracking_error)},
      {"iterations_mean", m.iterations_mean},
      {"validity_checks_mean", m.state_checks_mean},
      {"motion_checks_mean", m.motion_checks_mean},
      {"time_limited_runs", m.time_limited},
      {"plan_ms_mean", m.plan_ms_mean},
      {"validity_checks_per_s", m.checks_per_second},
      {"motion_checks_per_s", m.motion_checks_per_second},
      {"flights", m.flights},
      {"losses", m.losses},
      {"los_rate", valueOrNull(flown, m.los_rate)},
      {"los_upper95", valueOrNull(flown, m.los_upper95)},
      {"min_distance_m", valueOrNull(flown, m.min_distance)},
      {"max_tracking_error_m", valueOrNull(flown, m.max_tracking_error)},
      {"space_area_mean_m2", m.space_area_mean}};
  if (m.closed_loop) {  // a closed-loop scene's row (other scenes' JSON is as before)
    j["flown_arrival_mean"] =
        valueOrNull(flown || m.flown_arrival_mean > 0.0, m.flown_arrival_mean);
    if (m.method.ends_with("+cl")) {
      j["replans_mean"] = m.replans_mean;
      j["adopted_mean"] = m.adopted_mean;
      j["triggered_replans"] = m.triggered;
      j["stuck_ticks"] = m.stuck;
      j["refused_predictions"] = m.refused;
      j["untracked_flights"] = m.untracked;
      j["replan_ms_p50"] = m.replan_ms_p50;
      j["replan_ms_p99"] = m.replan_ms_p99;
      j["replan_ms_max"] = m.replan_ms_max;
      j["replan_ms"] = m.replan_ms;
      j["coverage"] = valueOrNull(m.coverage_checked > 0, m.coverage);
      j["coverage_slices"] = m.coverage_checked;
    }
  }
  if (!m.allocation.empty()) {  // a risk scene's row (other scenes' JSON is as before)
    j["allocation"] = m.allocation;
    j["levels"] = m.levels;
    j["risk_spent"] = m.risk_spent;
    j["allocation_rounds"] = m.allocation_rounds;
    j["allocation_arrivals"] = m.allocation_arrivals;
  }
  return j;
}

}  // namespace

std::vector<Identity> methodIdentities(const Scene& scene, const PlanOptions& opt,
                                       std::vector<Identity>* all) {
  std::vector<Identity> first;
  SceneGenerators generators(scene.registry());
  for (const std::string& method : opt.methods) {
    const auto given = opt.options.find(method);
    const MethodOptions o = given == opt.options.end() ? MethodOptions{} : given->second;
    for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
      const Identity id = generators.at(method, scene.obstacles[i], o).identity();
      if (i == 0)
        first.push_back(id);
      if (all)
        all->push_back(id);
    }
  }
  return first;
}

std::string planReportJson(const PlanReport& r, const ReportInputs& args,
                           const std::vector<Identity>& identities, const std::string& provenance) {
  nlohmann::json rows = nlohmann::json::array();
  const std::vector<std::string>& methods = args.methods;
  for (const MethodResult& row : r.rows) {
    const auto at = std::find(methods.begin(), methods.end(), row.generator);
    rows.push_back(rowJson(row, identities.at(static_cast<std::size_t>(at - methods.begin()))));
  }
  nlohmann::json j = {{"scene", r.scene.name},
                      {"scene_file", r.scene.path},
                      {"certificates", args.certificates},
                      {"alpha", r.scene.alpha},
                      {"space_time", r.moving},
                      {"ego_model", r.scene.fixedWing() ? "fixed_wing" : "holonomic"},
                      {"planner", r.scene.planner},
                      {"budget", budgetJson(r.scene)},
                      {"seed", args.seed},
                      {"rows", rows},
                      {"provenance", nlohmann::json::parse(provenance)}};
  if (r.scene.closedLoop()) {  // a closed-loop scene (other scenes' JSON is as before)
    const SensorConfig& c = *r.scene.sensor;
    const ReplanConfig& p = r.scene.replan;
    j["closed_loop"] = {
        {"sensor", {{"range_m", c.range}, {"rate_hz", c.rate}, {"noise_m", c.noise}}},
        {"replan",
         {{"period_s", p.period},
          {"iterations", p.iterations},
          {"particles", p.particles},
          {"window_s", p.window}}}};
  }
  if (r.scene.spaces.given) {  // a scene naming spaces (other scenes' JSON is as before)
    const SpacesConfig& c = r.scene.spaces;
    j["spaces"] = {{"cull", c.cull == Cull::reachable ? "reachable" : "none"}, {"batch", c.batch}};
    for (std::size_t k = 0; k < r.rows.size(); ++k) {
      j["rows"][k]["slices"] = r.rows[k].slices;
      j["rows"][k]["culled_slices"] = r.rows[k].culled;
      j["rows"][k]["spaces_s"] = r.rows[k].spaces_s;
    }
  }
  if (r.scene.risk > 0.0) {  // a risk scene (other scenes' JSON is as before)
    j["risk"] = r.scene.risk;
    j["track_certificates"] = args.track_certificates;
  }
  return j.dump();
}

}  // namespace obspace::experiments
