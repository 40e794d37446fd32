// obspace scene: writes a generated scene file: traffic scenes (planning/traffic.hpp) and airspace
// scenes (planning/airspace.hpp).

#include <iostream>
#include <memory>

#include <obspace/experiments/airspace.hpp>
#include <obspace/experiments/traffic.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "common.hpp"

namespace obspace::cli {

void addTrafficOptions(CLI::App& app, experiments::TrafficConfig& c) {
  app.add_option("--aircraft", c.aircraft, "motion-family obstacles (0-8)")
      ->capture_default_str()
      ->check(CLI::Range(0, 8));
  app.add_option("--departures", c.departures, "behavior-family obstacles (0-4)")
      ->capture_default_str()
      ->check(CLI::Range(0, 4));
  app.add_flag("--fixed-wing", c.fixed_wing, "a fixed-wing ego (Dubins curves, L1 guidance)");
  app.add_option("--window", c.window,
                 "[s] predicted means cross the corridor within +-this of the ego's nominal time")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 30.0));
  app.add_option("--traffic-iterations", c.iterations, "STRRTstar iterations per run")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000000}));
  app.add_option("--traffic-repetitions", c.repetitions, "planning runs per method")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--traffic-episodes", c.episodes, "flights per solved plan")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000000));
}

namespace {

void addAirspaceOptions(CLI::App& app, experiments::AirspaceConfig& c) {
  app.add_option("--obstacles", c.obstacles, "airspace: sensor-family obstacles (1-100000)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--airspace-iterations", c.iterations,
                 "airspace: planner iterations per run (0: 3,000,000 RRTConnect iterations, or "
                 "300,000 STRRTstar iterations with aircraft)")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{1000000000}));
  app.add_option("--airspace-repetitions", c.repetitions, "airspace: planning runs per method")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--airspace-episodes", c.episodes, "airspace: flights per solved plan")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000000));
  app.add_option("--airspace-aircraft", c.aircraft,
                 "airspace: moving aircraft (motion family) that leave within the leaving "
                 "window; the scene then plans in space-time (0-2000)")
      ->capture_default_str()
      ->check(CLI::Range(0, 2000));
  app.add_option("--airspace-leaves", c.leaves_min,
                 "airspace: [s] the earliest time an aircraft leaves the ego's altitude band")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 599.0));
  app.add_option("--airspace-leaves-max", c.leaves_max,
                 "airspace: [s] the latest time an aircraft leaves (>= --airspace-leaves)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 599.0));
}

struct SceneArgs {
  experiments::TrafficConfig traffic;
  experiments::AirspaceConfig airspace;
  bool is_traffic = false, is_airspace = false;
  std::uint64_t number = 1;
  std::string out = "-";
};

int runScene(const SceneArgs& a) {
  if (a.is_traffic == a.is_airspace)
    throw InvalidInput("scene: say which generator (--traffic or --airspace)");
  writeText(a.out, a.is_traffic ? experiments::makeTrafficScene(a.traffic, a.number).yaml
                                : experiments::makeAirspaceScene(a.airspace, a.number));
  return 0;
}

}  // namespace

Subcommand addScene(CLI::App& parent, const Context&) {
  auto a = std::make_shared<SceneArgs>();
  CLI::App* sub = parent.add_subcommand(
      "scene",
      "write a generated scene file: --traffic, conflict-rich moving traffic; --airspace, "
      "thousands of small obstacles");
  sub->add_flag("--traffic", a->is_traffic,
                "traffic scene: aircraft and departures crossing the ego's corridor near its time "
                "there (docs/planning.md, \"Traffic scenes\")");
  sub->add_flag("--airspace", a->is_airspace,
                "airspace scene: thousands of small standing obstacles in 10 km x 10 km "
                "(docs/scale.md, \"Airspace scenes\")");
  sub->add_option("--number", a->number, "the generator's scene number (>= 1; its seed)")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000000}));
  sub->add_option("--out", a->out, "scene file to write ('-': stdout)")->capture_default_str();
  addTrafficOptions(*sub, a->traffic);
  addAirspaceOptions(*sub, a->airspace);
  return {sub, [a] { return runScene(*a); }};
}

}  // namespace obspace::cli
