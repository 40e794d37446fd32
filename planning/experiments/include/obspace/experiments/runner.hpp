#pragma once
/// \file
/// Runs a scene end to end: obstacle spaces from each method's generator over the visible samples,
/// the same OMPL planner with the same seeds for every method (through ompl::tools::Benchmark, so
/// the runs also come out as an OMPL benchmark log), and Box2D flights of every solved plan
/// against fresh realisations of the obstacles.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <obspace/collision/moving_obstacle.hpp>
#include <obspace/experiments/flight.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/parallel.hpp>
#include <obspace/obstacle_space/samples.hpp>

namespace ompl::geometric {
class PathGeometric;
}  // namespace ompl::geometric

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// The wall-clock limit [s] of a run with an iteration budget: a guard against a budget far
/// larger than intended, not a budget (runs it ends are counted in MethodResult::time_limited).
inline constexpr double kIterationTimeLimit = 600.0;

struct PlanOptions {
  std::vector<std::string> methods{"nn", "bb", "ilp", "optimal", "gauss"};
  /// Options of a method by name (none: its defaults), read by its factory (sceneGenerator).
  std::map<std::string, MethodOptions> options;
  int repetitions = 0;  ///< planning runs per method (0: the scene's)
  int episodes = -1;    ///< flights per solved plan (-1: the scene's)
  std::uint64_t seed = 1;
  int threads = 2;  ///< flight threads, 0: all cores (any count gives the same result)
  /// Progress lines (for stderr); may be empty.
  std::function<void(const std::string&)> progress;
  /// Processes the planning runs spread over (cluster.hpp): repetition r runs on process
  /// r % processes, with its flights. Only process 0 gets the rows' results and the log (the
  /// others return rows with their spaces and no runs).
  Sharding sharding{};
  /// Runs first on every worker thread of the spaces and flights (Runtime::worker_start); the
  /// generators are the scene's (Scene::generators).
  std::function<void()> worker_start;
  /// Also fly each solved plan once more in the first episode (process 0), recording the ego's
  /// track (MethodResult::flown, for the HTML viewer); the results are unchanged.
  bool flown_tracks = false;
};

/// One tick of a recorded closed-loop flight (what the HTML viewer plays): its time, the
/// observations made then (obstacle index, observed position [m]), the spaces planned with from
/// then on (local time: 0 is the tick; empty once the plan is flown out) and, when the tick
/// adopted a new plan, the plan flown from then on (whole, from time 0).
struct ClosedLoopTick {
  double t = 0.0;
  std::vector<std::pair<std::size_t, Point2>> observations;
  std::vector<MovingObstacle> spaces;
  std::vector<Waypoint> adopted;
};

/// One method's results over all repetitions.
struct MethodResult {
  std::string method;
  int runs = 0, solved = 0;
  /// [m] length of the flown curve of each solved plan (the planned length without flights)
  double path_length_mean = 0.0, path_length_std = 0.0;
  /// [s] arrival time of each solved plan: planned arrival in space-time, flown time in planar
  /// scenes (the planned time at top speed without flights)
  double arrival_time_mean = 0.0, arrival_time_std = 0.0;
  /// Solved plans the ego could not fly within 10% of the separation (kTrackingLimit): their
  /// flights are not counted in flights, losses or the rates.
  int not_flyable = 0;
  double plan_ms_mean = 0.0;  ///< planner time per run [ms]
  /// Per run: planner iterations (IterationBudgeted) and validity and motion checks; with an
  /// iteration budget these, unlike the times and rates, are the same on every machine.
  double iterations_mean = 0.0, state_checks_mean = 0.0, motion_checks_mean = 0.0;
  /// Runs of an iteration budget that the wall-clock safety limit (kIterationTimeLimit) ended
  /// first: then the row depends on the machine (0 in every recorded result).
  int time_limited = 0;
  double checks_per_second = 0.0;  ///< state validity checks per second of planning
  double motion_checks_per_second = 0.0;
  std::uint64_t flights = 0, losses = 0;  ///< episodes flown and those with a loss of separation
  double los_rate = 0.0, los_upper95 = 1.0;
  /// [m] closest ego-obstacle distance over the flyable plans' flights (infinity: none flown;
  /// reports write null)
  double min_distance = 0.0;
  /// [m] over the flyable plans' flights (reports write null when none was flown)
  double max_tracking_error = 0.0;
  /// [m] largest tracking error of the plans that were not flyable (0: none)
  double unflyable_tracking_error = 0.0;
  /// Why no run could start ("" when they could): the start or goal lies in this method's space.
  std::string reason;
  double space_area_mean = 0.0;  ///< [m^2] mean area of this method's obstacle spaces
  /// Slices in all, and those not generated (placeholders in spaces) when the scene culls by the
  /// reachable region (SpacesConfig::cull).
  std::uint64_t culled = 0, slices = 0;
  double spaces_s = 0.0;  ///< wall time [s] building this row's spaces (machine-dependent)
  std::vector<MovingObstacle> spaces;        ///< per obstacle
  std::vector<std::vector<Waypoint>> paths;  ///< solved plans (timed, world frame)
  /// With PlanOptions::flown_tracks: the ego's flown track of each plan of paths (in their
  /// order) in the first episode, every simulation step; otherwise empty.
  std::vector<std::vector<Waypoint>> flown;
  /// The method whose generator made the spaces (method itself, or "nn" for a risk scene's
  /// "nn+alloc" row).
  std::string generator;
  /// Risk scenes (Scene::risk > 0): "uniform" or "allocated" ("" otherwise); each obstacle's
  /// level; the budget spent, sum of (1 - level); the allocation's planning attempts and its best
  /// arrival after each (allocated rows). Flights of plans that are not flyable count as losses.
  std::string allocation;
  std::vector<double> levels;
  double risk_spent = 0.0;
  int allocation_rounds = 0;
  std::vector<double> allocation_arrivals;
  /// Closed-loop scenes (Scene::closedLoop()): every row's mean flown arrival [s] (until within
  /// the goal tolerance), and the "<method>+cl" rows' closed-loop flights (the scene's episodes)
  /// of the method's first solved plan it can fly (runs and solved are the open-loop row's):
  /// replans, plans adopted, replans brought forward by an invalid plan, ticks with an invalid
  /// plan and none found (stuck), predictions the model refused, replan latency [ms] (median,
  /// 99th percentile, largest: machine-dependent), the share of predicted slices holding the
  /// true position, and flights whose tracking error passed kTrackingLimit (counted in flights).
  bool closed_loop = false;
  double flown_arrival_mean = 0.0;
  double replans_mean = 0.0, adopted_mean = 0.0;
  std::uint64_t triggered = 0, stuck = 0, refused = 0, untracked = 0;
  double replan_ms_p50 = 0.0, replan_ms_p99 = 0.0, replan_ms_max = 0.0;
  std::vector<double> replan_ms;  ///< every replan's latency [ms], sorted
  /// With PlanOptions::flown_tracks, a "+cl" row's first flight of its first plan, tick by tick
  /// (paths and flown then hold that flight's final plan and flown track).
  std::vector<ClosedLoopTick> closed_record;
  double coverage = 0.0;
  std::uint64_t coverage_checked = 0;
};

struct PlanReport {
  Scene scene;
  bool moving = false;                                     ///< planned in (x, y, t)
  std::vector<double> times;                               ///< slice times [s] (moving scenes)
  std::vector<std::vector<PointMatrix>> visible;           ///< per obstacle, per slice, world frame
  std::vector<std::vector<ObstacleTrack>> example_tracks;  ///< a few episodes, per obstacle
  std::vector<MethodResult> rows;
  std::string ompl_log;  ///< ompl::tools::Benchmark's log of every run
};

/// Risk scenes plan with the separation radius grown by the tracking limit (kTrackingLimit), so
/// that a flyable plan whose tubes hold the true tracks keeps its true separation.
Scene planningScene(const Scene& scene);

/// Runs the scene: the stages below in order. Throws InvalidInput for an unknown method or a model
/// that cannot serve, and rethrows the first error of a planning run or flight (with its message).
/// Makes its generators from the scene's registry (Scene::generators: the program's, with `nn`).
PlanReport runScene(const Scene& scene, const PlanOptions& options);

// The stages of runScene, each usable (and tested) on its own.

/// A scene obstacle with its family instance (built now unless loadScene built it).
struct PlacedObstacle {
  SceneObstacle spec;
  scenarios::InstancePtr instance;
  /// Instance coordinates [m] to the world: rotated about the anchor, anchor moved to position.
  PointMatrix toWorld(const PointMatrix& local) const;
};
std::vector<PlacedObstacle> placeObstacles(const Scene& scene);

/// Visible samples in the world frame, per obstacle, per slice time (one set for a static
/// obstacle; for one that leaves, the times up to its leaving, slicesUntil), from the streams
/// "plan/visible" (seed, obstacle, slice).
std::vector<std::vector<PointMatrix>> drawVisible(const std::vector<PlacedObstacle>& obstacles,
                                                  const std::vector<double>& times,
                                                  std::uint64_t seed);

/// Throws InvalidInput (naming the registered methods) unless the registry has every method.
void requireKnownMethods(const GeneratorRegistry& registry,
                         const std::vector<std::string>& methods);

/// Builds the generators of the methods once each from the registry (per distinct family and model
/// of the obstacles, sceneGenerator), failing on an unknown method, a bad option or a visible
/// sample count a generator does not accept (naming the scene file and obstacle) before any work.
class GeneratorSet {
 public:
  GeneratorSet(const GeneratorRegistry& registry, const std::vector<std::string>& methods,
               const std::vector<PlacedObstacle>& obstacles, const std::string& scene_path = "",
               const std::map<std::string, MethodOptions>& options = {});
  /// The generator of method m for obstacle i.
  const Generator& at(std::size_t m, std::size_t i) const;
  /// The scale of method m's spaces for obstacle i at alpha and scene time t: its certificate's
  /// (the obstacle's `certificates` key) at the slice's lead time, else 1.
  double scale(std::size_t m, std::size_t i, double alpha, double t) const;
  /// "FILE: obstacles[i] (family)": how messages name obstacle i.
  std::string obstacleName(std::size_t i) const;
  /// Distinct generators built (one per method, family and model: SceneGenerators).
  std::size_t built() const { return built_; }

 private:
  std::vector<std::vector<GeneratorPtr>> generators_;  // [method][obstacle], shared
  // [method][obstacle]: the obstacle's certificate for the method, if any
  std::vector<std::vector<std::optional<scenarios::Certificate>>> certificates_;
  std::size_t built_ = 0;
  std::vector<double> time_offsets_;  // per obstacle [s]
  std::vector<std::string> names_;    // per obstacle, for messages
};

/// A risk scene's rows for method m (docs/planning.md, "Risk budgets"): the uniform row and the
/// allocated row ("<method>+alloc"). Base spaces come from each obstacle's track certificate's
/// base alpha; the allocation (allocateRisk) plans on an independent allocation draw of the
/// visible samples (streams "plan/visible" under seed streamSeed("plan/risk-draw", seed)), and
/// its levels are then applied to `visible`'s spaces. Throws InvalidInput naming the obstacle
/// when one has no track certificate for the method.
std::vector<MethodResult> riskRows(const Scene& scene, const std::string& method,
                                   const GeneratorSet& generators, std::size_t m,
                                   const std::vector<PlacedObstacle>& obstacles,
                                   const std::vector<std::vector<PointMatrix>>& visible,
                                   const std::vector<double>& times, std::uint64_t seed);

/// One planning run of the scene's planner and budget on the given spaces (per obstacle),
/// shortcut and made flyable, or nothing when it found no solution.
std::optional<std::vector<Waypoint>> planOnce(const Scene& scene,
                                              const std::vector<MovingObstacle>& spaces,
                                              std::uint64_t seed);

class PlanningProblem;
/// The same on a problem already built for the scene, on its current field (its start and goal
/// are the scene's).
std::optional<std::vector<Waypoint>> planOn(PlanningProblem& problem, const Scene& scene,
                                            std::uint64_t seed);

class ReachableRegion;
/// Method m's obstacle spaces: row.spaces (per obstacle, per slice) and row.space_area_mean, the
/// obstacles spread over `workers` (a thread count of 0: all cores; any count gives the same row).
/// With a reachable region (reach.hpp), only the slices that can matter to a plan are generated,
/// the others hold placeholders (row.culled counts them; the mean area is over the generated
/// ones), and a generated space outside its assumed bound is refused (InvalidInput). With batch,
/// a generator that batches (nn) gets every generated slice of every obstacle in batched calls
/// (Generator::generateSpaces; SpacesConfig::batch). An obstacle with more than one visible set
/// but fewer than the times (drawVisible: it leaves) gets MovingObstacle::until at its last one.
MethodResult buildSpaces(const std::string& method, const GeneratorSet& generators, std::size_t m,
                         const std::vector<std::vector<PointMatrix>>& visible,
                         const std::vector<double>& times, double alpha, const Workers& workers = 1,
                         const ReachableRegion* reach = nullptr, bool batch = false);

/// n true realisations of a placed obstacle (Instance::realise, world frame) as tracks sampled
/// every dt seconds of scene time from 0 to end (one position for a static obstacle; for one that
/// leaves, up to the first step at or after it, with ObstacleTrack::until set), drawn from rng in
/// one call.
std::vector<ObstacleTrack> realiseTracks(const PlacedObstacle& o, int n, double dt, double end,
                                         scenarios::Rng& rng);

/// The step and the end [s] of a scene's true tracks: trackStep(slice), and the horizon plus the
/// flights' settling time and a second.
std::pair<double, double> trackSpan(const Scene& scene);

/// True motions of every obstacle for each flight episode (the same for every method and plan),
/// from the streams "plan/truth" (seed, obstacle): [episode][obstacle].
std::vector<std::vector<ObstacleTrack>> realiseTruths(const Scene& scene,
                                                      const std::vector<PlacedObstacle>& obstacles,
                                                      int episodes, std::uint64_t seed);

/// The flight settings of the scene's ego.
FlightConfig flightConfig(const Scene& scene);

/// What the flights of one plan found.
struct FlightSummary {
  std::uint64_t flights = 0, losses = 0;
  double min_distance = 0.0;        ///< [m] (infinity without flights)
  double max_tracking_error = 0.0;  ///< [m]
  double length = 0.0;              ///< [m] flown curve (the ego flies the same in every episode)
  double duration = 0.0;            ///< [s] flown until within the goal tolerance
};

/// A plan is flown as planned when the largest distance between flown and planned position stays
/// within this share of the separation radius; rows count the others as not flyable.
inline constexpr double kTrackingLimit = 0.10;
/// Flies the plan against every episode on `workers` (parallelFor: a failing flight fails the call
/// with its message). Deterministic whatever the thread count.
FlightSummary flyPlan(const std::vector<Waypoint>& plan,
                      const std::vector<std::vector<ObstacleTrack>>& episodes,
                      const FlightConfig& config, const Workers& workers);

class PlanningProblem;
struct SpaceTimeContext;
/// The plan the ego flies: a holonomic space-time plan, its steady waypoints dropped, gets
/// parabolic corner blends (blendCorners) when they fit and the blended path is still clear of the
/// obstacles (checked on the problem's current field); otherwise, and for other plans, the plan
/// itself. STRRTstar's holonomic plans obey the problem's corner rule, so their blends always fit
/// and are clear.
std::vector<Waypoint> flyable(const std::vector<Waypoint>& plan, const Scene& scene,
                              const PlanningProblem& problem);

/// Deterministic shortcutting of a solved path: from each kept state, jump to the farthest later
/// state a motion reaches (OMPL's PathSimplifier draws from a process-wide random sequence). With
/// a space-time context that has a corner rule, a shortcut must also leave both its corners
/// flyable (the straight motions on either side taken whole, as flyable() merges them).
void shortcutPath(ompl::geometric::PathGeometric& path, const SpaceTimeContext* context = nullptr);

/// Planar length [m] of a timed path.
double planarLength(const std::vector<Waypoint>& path);

/// Sums over the runs of one method, turned into MethodResult's means by summarise().
struct RunTotals {
  double length = 0.0, length_sq = 0.0, ms = 0.0, checks_per_s = 0.0, motions_per_s = 0.0;
  double arrival = 0.0, arrival_sq = 0.0;
  double iterations = 0.0, state_checks = 0.0, motion_checks = 0.0;
};
/// Fills the row's means, spread, rates and Wilson bound from its totals and counts.
void summarise(MethodResult& row, const RunTotals& totals);

}  // namespace obspace::experiments
