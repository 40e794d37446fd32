#pragma once
/// \file
/// Traffic scenes: reproducible conflict-rich moving scenes from a seed (docs/planning.md,
/// "Traffic scenes"). The ego crosses an airspace on a straight corridor; every obstacle is
/// placed and timed so that its predicted mean position crosses the corridor within a few
/// seconds of the ego's own nominal time there, from the north or the south.

#include <cstdint>
#include <string>
#include <vector>

#include <obspace/experiments/runner.hpp>
#include <obspace/scenarios/family.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// The generator's parameters, with the defaults every recorded traffic result uses. They were
/// fixed before anything was measured with them.
struct TrafficConfig {
  int aircraft = 3;         ///< motion-family obstacles (0..8)
  int departures = 1;       ///< behavior-family obstacles (0..4)
  bool fixed_wing = false;  ///< the ego: holonomic, or fixed-wing (Dubins, L1 guidance)
  /// [s] each obstacle's predicted mean crosses the corridor within +-window of the ego's nominal
  /// time at the crossing point (flying the corridor at top speed).
  double window = 3.0;
  /// [m] crossing points are drawn uniformly in [-corridor, corridor] along the corridor (the
  /// ego flies from x = -4500 to x = 4500 m at y = 0 in a world of [-5000, 5000] m each way).
  double corridor = 3000.0;
  /// [rad] the obstacles cross at 90 degrees to the corridor plus a uniform angle in +-skew.
  double skew = 0.5;
  int visible = 100;                  ///< visible samples per obstacle space
  std::uint64_t iterations = 100000;  ///< STRRTstar iterations per run
  int repetitions = 5;                ///< planning runs per method
  int episodes = 20;                  ///< flights per solved plan
};

/// Where one obstacle's predicted mean crosses the corridor (y = 0).
struct TrafficCrossing {
  std::string family;
  double x = 0.0;        ///< [m] crossing point
  double t = 0.0;        ///< [s] scene time of the crossing
  double heading = 0.0;  ///< [rad] direction of travel there
};

/// A generated traffic scene: its YAML text and, in obstacle order, each obstacle's crossing and
/// the family instance the generator built for it (a SceneObstacle's `built`, so that loading the
/// scene need not build it again).
struct TrafficScene {
  std::string yaml;
  std::vector<TrafficCrossing> crossings;
  std::vector<scenarios::InstancePtr> instances;
};

/// Traffic scene number `scene` (>= 1) of the generator: the same text for the same config and
/// scene number on every machine. The YAML names each obstacle's crossing in a comment and parses
/// as a valid scene (parseScene + buildSceneObstacles); an obstacle whose central region
/// would cover the ego's start or goal is drawn again. Throws InvalidInput for a config out of
/// range. Builds each obstacle's family instance to find its predicted mean (a behavior instance
/// fits its GMM: a few seconds).
TrafficScene makeTrafficScene(const TrafficConfig& config, std::uint64_t scene);

/// The ego's nominal time [s] at corridor point x: flying the corridor at top speed.
double trafficNominalTime(double x);

/// One method over a sweep of scenes, against a reference method (bb by default).
struct SweepMethod {
  std::string method;
  int runs = 0, solved = 0;  ///< pooled over the scenes
  /// Largest number of runs this method solved fewer than the reference in one scene (0: never
  /// fewer), and that scene's number.
  int worst_solve_deficit = 0;
  std::uint64_t worst_solve_scene = 0;
  /// Arrival ratio to the reference (mean arrival / the reference's) in the scenes where both
  /// solved a run: how many, their mean, the worst (largest) and a 95% interval of the mean
  /// (Student t over scenes; empty below two scenes).
  int ratio_scenes = 0;
  double ratio_mean = 0.0, ratio_worst = 0.0, ratio_lo = 0.0, ratio_hi = 0.0;
  std::uint64_t worst_ratio_scene = 0;
  /// Loss of separation per flight, pooled: flights, losses and the 95% Wilson upper bound.
  std::uint64_t flights = 0, losses = 0;
  double los_upper95 = 0.0;
  int not_flyable = 0;
};

/// Per method, the sweep's pooled numbers from each scene's rows (rows[s][m]: scene numbers[s],
/// method m, in the same method order in every scene). Throws InvalidInput when the reference is
/// not among the methods.
std::vector<SweepMethod> summariseSweep(const std::vector<std::vector<MethodResult>>& rows,
                                        const std::vector<std::uint64_t>& numbers,
                                        const std::string& reference = "bb");

/// The two-sided 95% quantile of Student's t with df >= 1 degrees of freedom.
double studentT975(int df);

}  // namespace obspace::experiments
