#pragma once
/// \file
/// Planning scenes: a world, an ego UAV with its start, goal, speed and separation radius, the
/// uncertain obstacles (family, instance, placement, visible samples), the planner and how many
/// plans and flights to run. Read from YAML (docs/planning.md lists every key); every key is
/// checked and a bad one is refused with an InvalidInput that names it.

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <obspace/experiments/track_certificate.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/polygon.hpp>
#include <obspace/scenarios/certify.hpp>
#include <obspace/scenarios/family.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// One uncertain obstacle of a scene.
struct SceneObstacle {
  std::string family;          ///< "motion", "behavior" or "sensor"
  std::uint64_t instance = 0;  ///< the family's instance seed
  Point2 position{0.0, 0.0};   ///< [m] where the instance's anchor sits in the world
  double rotation = 0.0;       ///< [rad] rotation of the instance about its anchor
  double time_offset = 0.0;    ///< [s] the instance's own time at scene time 0
  int visible = 100;           ///< visible samples per obstacle space
  std::string model;           ///< nn: a model file for this obstacle (empty: the shipped one)
  /// [s] Scene time at which a moving obstacle leaves the ego's airspace (scene key `leaves`; an
  /// aircraft leaving the area or the ego's altitude band): its spaces end at the first slice at
  /// or after it and its true track at it; absent from every check and flight afterwards.
  /// Infinite (the default): present over the whole horizon. Not with a closed loop or a risk
  /// budget (docs/planning.md, "Obstacles that leave").
  double leaves = std::numeric_limits<double>::infinity();
  bool leavesEarly() const { return std::isfinite(leaves); }
  /// method -> certificate (obspace certify), read once by loadScene or applyCertificate: that
  /// method's spaces of this obstacle are scaled by its scale at the scene's alpha and each
  /// slice's lead time (attachCertificate checks everything when it is attached).
  std::map<std::string, scenarios::Certificate> certificates;
  /// method -> track certificate (scene key risk.certificates, plan --track-certificate): with a
  /// risk budget, that method's spaces of this obstacle are its base spaces scaled to a level.
  std::map<std::string, TrackCertificate> track_certificates;
  /// The family's instance, built once by loadScene (a behavior instance fits its GMM, about a
  /// second); runScene builds it when empty.
  scenarios::InstancePtr built;
};

/// How the ego flies: a holonomic point (ground robots: any direction, may stop) or a fixed-wing
/// UAV (forward speed in [min_speed, speed], turn rate at most speed / turn_radius).
enum class EgoModel { holonomic, fixed_wing };

/// Plans for a fixed-wing ego use Dubins curves of this many times its turn radius, so the
/// guidance law keeps turn-rate authority to correct errors on the tightest planned arc
/// (docs/planning.md).
inline constexpr double kPlanTurnMargin = 1.25;

/// What the ego observes in flight (scene key `sensor`; docs/planning.md, "Closed loop"): every
/// obstacle whose true position lies within `range` of the ego, `rate` times a second of
/// simulated time, as its true position plus Gaussian noise of `noise` metres per axis.
struct SensorConfig {
  double range = 1500.0;  ///< [m]
  double rate = 1.0;      ///< [Hz]
  double noise = 5.0;     ///< [m] standard deviation per axis
};

/// How a closed-loop flight replans (scene key `replan`; docs/planning.md, "Closed loop").
struct ReplanConfig {
  double period = 2.0;              ///< [s] of simulated time between replans
  std::uint64_t iterations = 5000;  ///< planner iterations per replan
  int particles = 1000;             ///< simulated flights per obstacle in the predictor's pool
  double window = 10.0;             ///< [s] the latest observations the predictor weighs
};

/// Which obstacle slices a space-time scene generates (scene key `spaces: {cull: ...}`; reach.hpp,
/// docs/scale.md "Culling by the reachable region"): every one (none, the default), or only those
/// the ego's reachable region can meet (reachable).
enum class Cull { none, reachable };

/// How a scene's obstacle spaces are built (scene key `spaces: {cull, batch}`; docs/scale.md,
/// "Spaces at scale").
struct SpacesConfig {
  Cull cull = Cull::none;  ///< space-time scenes without closed loop or risk budget only
  /// A generator that batches (nn) gets every obstacle's and slice's samples in batched forward
  /// passes (Generator::generateSpaces) instead of one set at a time: faster, and the spaces'
  /// last bits may differ from one-at-a-time ones.
  bool batch = false;
  /// The scene file has the key: reports then carry each row's slices, culled slices and build
  /// time, so a scene can be compared with and without culling or batching.
  bool given = false;
};

struct Scene {
  std::string name;
  std::string path;  ///< the file it was read from
  double alpha = 0.9;
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;  ///< world bounds [m]
  Point2 start{0.0, 0.0}, goal{0.0, 0.0};         ///< [m]
  double speed = 0.0;                             ///< ego speed bound and cruise speed [m/s]
  double separation = 0.0;                        ///< required separation radius [m]
  double acceleration = 0.0;                      ///< ego acceleration limit [m/s^2]
  double goal_tolerance = 0.0;                    ///< [m]
  EgoModel ego_model = EgoModel::holonomic;       ///< ego.model
  double turn_radius = 0.0;    ///< fixed-wing: smallest turn radius at top speed [m]
  double min_speed = 0.0;      ///< fixed-wing: slowest forward speed [m/s] (> 0)
  double start_heading = 0.0;  ///< fixed-wing: heading at the start [rad] (default: to the goal)
  double horizon = 0.0;        ///< planned time span [s]
  double slice = 0.0;          ///< time between obstacle-space slices [s]
  /// Flight simulation step [s]; default 0.05, or for a fixed-wing ego the largest step its
  /// guidance resolves (kLookaheadShare * planTurnRadius / speed / kLookaheadSteps) when smaller.
  double control_step = 0.05;
  std::string planner = "RRTConnect";  ///< one of plannerNames() (planners.hpp)
  /// Planner budget per run: plan_iterations > 0 (scene key planner.iterations) is a count of
  /// planner iterations (IterationBudgeted, planners.hpp), the same on every machine; else
  /// plan_time (planner.time) is a wall-clock budget [s]. A scene gives one of the two.
  std::uint64_t plan_iterations = 0;
  double plan_time = 1.0;  ///< wall-clock budget per run [s] (plan_iterations == 0)
  /// Largest step of one tree extension (scene key planner.range), in the planner's distance
  /// (metres in the plane; a space-time ego's Dubins length plus the weighted time gap); 0: the
  /// planner's own default (OMPL's and STRRTstar's: 20% of the space's maximum extent).
  double plan_range = 0.0;
  int repetitions = 10;  ///< planning runs per method
  int episodes = 100;    ///< flights per solved plan
  std::vector<SceneObstacle> obstacles;
  /// Flight-level risk budget D in (0, 1) (scene key risk, plan --risk; 0: none, every space
  /// holds alpha): each method plans with every obstacle's track-certified tube at a level a_i,
  /// sum of (1 - a_i) <= D, uniform and allocated (risk.hpp, docs/planning.md "Risk budgets").
  double risk = 0.0;
  std::vector<double> risk_ladder;  ///< levels allocation climbs (empty: defaultRiskLadder())
  int risk_rounds = 4;              ///< planning attempts of the allocation at most
  /// Closed loop (scene key sensor, plan --closed-loop): every solved plan is also flown with
  /// observation and receding-horizon replanning (closed_loop.hpp). Space-time scenes only.
  std::optional<SensorConfig> sensor;
  ReplanConfig replan;  ///< closed loop: scene key replan
  /// A closed-loop replan's problem (closed_loop.cpp; a scene file has neither): the ego leaves
  /// the start at start_time [s], and a holonomic ego flies into it straight from `approach` at
  /// time 0, so the plan's first corner is held to the corner rule like the others.
  double start_time = 0.0;
  std::optional<Point2> approach;
  SpacesConfig spaces;  ///< scene key spaces
  /// The registry every generator of the scene is made by (sceneGenerator): the program's,
  /// given to parseScene or loadScene; null: builtinGenerators() (no nn).
  std::shared_ptr<const GeneratorRegistry> generators;

  /// *generators, or builtinGenerators() when none is set.
  const GeneratorRegistry& registry() const {
    return generators ? *generators : builtinGenerators();
  }
  bool closedLoop() const { return sensor.has_value(); }

  /// True if some obstacle moves (then planning is in (x, y, t)); false: planar.
  bool moving() const;
  bool fixedWing() const { return ego_model == EgoModel::fixed_wing; }
  /// The Dubins radius plans use (fixed-wing): turn_radius * kPlanTurnMargin.
  double planTurnRadius() const { return turn_radius * kPlanTurnMargin; }
  /// Slice times 0, slice, 2 slice, ... up to and including the horizon (moving scenes).
  std::vector<double> sliceTimes() const;
  /// True if some obstacle leaves before the horizon (SceneObstacle::leaves).
  bool leaving() const;
};

/// How many of the slice times (increasing, from 0) an obstacle that leaves at `leaves` [s] has:
/// those up to and including the first at or after it (all of them for an infinite `leaves`).
std::size_t slicesUntil(const std::vector<double>& times, double leaves);

/// The generator a scene uses for method on obstacle o, made by the registry (the scene's,
/// Scene::registry()): the method's options (none by default) with the obstacle's family and
/// model offered as context (nn reads them; others ignore them).
GeneratorPtr sceneGenerator(const GeneratorRegistry& registry, const std::string& method,
                            const SceneObstacle& o, const MethodOptions& options = {});

/// sceneGenerator made once per (method, family, model): the obstacles of one family and model
/// share their generator, so nn loads a model once, not once per obstacle. A method's options are
/// those of its first request.
class SceneGenerators {
 public:
  explicit SceneGenerators(const GeneratorRegistry& registry) : registry_(&registry) {}
  const Generator& at(const std::string& method, const SceneObstacle& o,
                      const MethodOptions& options = {}) {
    return *shared(method, o, options);
  }
  /// The same generator, shared (to keep it beyond this object).
  GeneratorPtr shared(const std::string& method, const SceneObstacle& o,
                      const MethodOptions& options = {});
  /// Generators made so far.
  std::size_t size() const { return made_.size(); }

 private:
  const GeneratorRegistry* registry_;
  std::map<std::tuple<std::string, std::string, std::string>, GeneratorPtr> made_;
};

/// Lead time [s] of obstacle o's space at scene time t: the instance's own time, time_offset + t
/// (what a certificate of a moving family must cover).
inline double leadTime(const SceneObstacle& o, double t) {
  return o.time_offset + t;
}

/// Attaches a certificate to obstacle o (index i of the scene) for method: refused
/// (InvalidInput, one line naming the scene file and `where`, by default "obstacles[i] (family,
/// method m)") unless it is for the identity of the generator the scene builds (sceneGenerator),
/// o's visible sample count, o's family, the scene's alpha and, for a moving family, the lead
/// time of every slice.
void attachCertificate(SceneObstacle& o, std::size_t i, const std::string& method,
                       const scenarios::Certificate& cert, const Scene& scene,
                       const std::string& where = "");

/// Attaches the certificate to every obstacle of its family, for the method named like its
/// identity's method or as `method` when given (what `obspace plan --certificate` does); returns
/// how many; throws if none or one does not match.
std::size_t applyCertificate(Scene& scene, const std::string& path, const std::string& method = "");

/// The scene's planner budget for people: "20000 iterations" or "1.5 s".
std::string budgetText(const Scene& scene);

/// "" if the scene's planner can plan it, else why not: RRTstar needs a symmetric space (not a
/// fixed-wing ego's Dubins curves), STRRTstar a moving obstacle. Checked by loadScene and by
/// `plan --planner`.
std::string plannerMismatch(const Scene& scene);

/// "" if the scene can be flown closed loop (or is not), else why not: it needs a moving obstacle,
/// no risk budget and no obstacle that leaves. Checked by parseScene and by `plan --closed-loop`
/// (with culling, cullMismatch refuses it).
std::string closedLoopMismatch(const Scene& scene);

/// "" unless the scene has an obstacle that leaves (SceneObstacle::leaves) and a closed loop or a
/// risk budget, which do not model it; else why not. Checked by parseScene (through
/// closedLoopMismatch for the closed loop) and by runScene (which sees `plan --closed-loop` and
/// `--risk`).
std::string leavingMismatch(const Scene& scene);

/// "" if the scene's culling (SpacesConfig::cull) applies to it, else why not: it needs a moving
/// obstacle, and neither a closed loop (its replans cut spaces at later times) nor a risk budget
/// (its levels scale every space). Checked by parseScene and by runScene (which sees `plan
/// --closed-loop` and `--risk`).
std::string cullMismatch(const Scene& scene);

/// Parses and validates a scene's YAML text (`path` names it in messages and anchors relative
/// model and certificate paths); the obstacles' family instances are not built yet. The scene's
/// generators come from `generators` (Scene::generators; null: the classical ones). Throws
/// InvalidInput naming the file and the bad key.
Scene parseScene(const std::string& text, const std::string& path,
                 std::shared_ptr<const GeneratorRegistry> generators = nullptr);

/// Builds each obstacle's family instance (a behavior instance fits its GMM), refuses an obstacle
/// whose central region overlaps the ego's start or goal, and checks an obstacle's own nn model
/// (`model` key) at load: its accepted sample counts against `visible`, and its fit on a visible
/// draw of the obstacle at the scene's alpha (a model that does not fit the obstacle is refused,
/// naming the obstacle).
void buildSceneObstacles(Scene& scene);

/// Reads and validates a scene file: parseScene + buildSceneObstacles.
Scene loadScene(const std::string& path,
                std::shared_ptr<const GeneratorRegistry> generators = nullptr);

}  // namespace obspace::experiments
