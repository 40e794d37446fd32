#include <obspace/experiments/closed_loop.hpp>
#include <obspace/experiments/planners.hpp>
#include <obspace/experiments/problem.hpp>
#include <obspace/experiments/reach.hpp>
#include <obspace/experiments/risk.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/jobs.hpp>
#include <obspace/obstacle_space/limits.hpp>
#include <obspace/obstacle_space/parallel.hpp>
#include <obspace/scenarios/certify.hpp>
#include <obspace/scenarios/family.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/tools/benchmark/Benchmark.h>

namespace obspace::experiments {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::uint64_t runSeed(std::uint64_t seed, int rep) {
  return scenarios::streamSeed("plan/planner", seed, static_cast<std::uint64_t>(rep));
}

// What one planning run (a method, a repetition) produced: on the process that ran it, then
// on process 0, which folds every run into the rows in (method, repetition) order.
struct RunRecord {
  std::size_t method = 0;
  int rep = 0;
  ompl::tools::Benchmark::RunProperties properties;  // OMPL's log of the run
  ompl::tools::Benchmark::RunProgressData progress;
  double seconds = 0.0, state_checks = 0.0, motion_checks = 0.0;
  std::uint64_t iterations = 0;
  bool time_limited = false;  // an iteration budget's run ended by kIterationTimeLimit
  bool solved = false;
  std::vector<Waypoint> plan;  // as flown
  double length = 0.0, arrival = 0.0;
  bool flyable = false;
  FlightSummary flight;
  // Its record, as the job engine carries it (RecordCodec's default).
  void write(RecordWriter& w) const;
  static RunRecord read(RecordReader& r);
};

// The scene's planner for one run: its name, iteration budget and range (planner.range).
ob::PlannerPtr scenePlanner(const Scene& scene, const ob::SpaceInformationPtr& si,
                            const std::optional<SpaceTimeContext>& context) {
  ob::PlannerPtr planner = makePlanner(scene.planner, si, context);
  dynamic_cast<IterationBudgeted&>(*planner).setIterationLimit(scene.plan_iterations);
  if (scene.plan_range > 0.0) {
    std::ostringstream range;
    range.precision(17);
    range << scene.plan_range;
    if (!planner->params().setParam("range", range.str()))
      throw InvalidInput("planner.range: " + scene.planner + " has no range to set");
  }
  return planner;
}

void writeMap(RecordWriter& w, const std::map<std::string, std::string>& m) {
  w.u64(m.size());
  for (const auto& [k, v] : m)
    w.str(k).str(v);
}

std::map<std::string, std::string> readMap(RecordReader& r) {
  std::map<std::string, std::string> m;
  for (std::uint64_t n = r.u64(); n > 0; --n) {
    std::string k = r.str();
    m[k] = r.str();
  }
  return m;
}

void RunRecord::write(RecordWriter& w) const {
  const RunRecord& run = *this;
  w.u64(run.method).u64(static_cast<std::uint64_t>(run.rep));
  writeMap(w, run.properties);
  w.u64(run.progress.size());
  for (const auto& m : run.progress)
    writeMap(w, m);
  w.f64(run.seconds).f64(run.state_checks).f64(run.motion_checks).u64(run.solved);
  w.u64(run.iterations).u64(run.time_limited);
  std::vector<double> plan;
  for (const Waypoint& p : run.plan)
    plan.insert(plan.end(), {p.p.x(), p.p.y(), p.t});
  w.f64s(plan).f64(run.length).f64(run.arrival).u64(run.flyable);
  const FlightSummary& f = run.flight;
  w.u64(f.flights).u64(f.losses).f64(f.min_distance).f64(f.max_tracking_error).f64(f.length);
  w.f64(f.duration);
}

RunRecord RunRecord::read(RecordReader& r) {
  RunRecord run;
  run.method = r.u64();
  run.rep = static_cast<int>(r.u64());
  run.properties = readMap(r);
  run.progress.resize(r.u64());
  for (auto& m : run.progress)
    m = readMap(r);
  run.seconds = r.f64();
  run.state_checks = r.f64();
  run.motion_checks = r.f64();
  run.solved = r.u64() != 0;
  run.iterations = r.u64();
  run.time_limited = r.u64() != 0;
  const std::vector<double> plan = r.f64s();
  for (std::size_t k = 0; k + 2 < plan.size(); k += 3)
    run.plan.push_back({Point2(plan[k], plan[k + 1]), plan[k + 2]});
  run.length = r.f64();
  run.arrival = r.f64();
  run.flyable = r.u64() != 0;
  FlightSummary& f = run.flight;
  f.flights = r.u64();
  f.losses = r.u64();
  f.min_distance = r.f64();
  f.max_tracking_error = r.f64();
  f.length = r.f64();
  f.duration = r.f64();
  return run;
}

// Adds one run to its method's row and totals.
void foldRun(MethodResult& row, RunTotals& t, const RunRecord& run, bool unflyable_fails) {
  ++row.runs;
  t.ms += 1000.0 * run.seconds;
  t.checks_per_s += run.seconds > 0.0 ? run.state_checks / run.seconds : 0.0;
  t.motions_per_s += run.seconds > 0.0 ? run.motion_checks / run.seconds : 0.0;
  t.iterations += static_cast<double>(run.iterations);
  t.state_checks += run.state_checks;
  t.motion_checks += run.motion_checks;
  row.time_limited += run.time_limited ? 1 : 0;
  if (!run.solved)
    return;
  ++row.solved;
  t.length += run.length;
  t.length_sq += run.length * run.length;
  t.arrival += run.arrival;
  t.arrival_sq += run.arrival * run.arrival;
  row.paths.push_back(run.plan);
  if (run.flyable) {
    row.flights += run.flight.flights;
    row.losses += run.flight.losses;
    row.min_distance = std::min(row.min_distance, run.flight.min_distance);
    row.max_tracking_error = std::max(row.max_tracking_error, run.flight.max_tracking_error);
  } else {
    ++row.not_flyable;
    if (unflyable_fails) {  // a risk budget counts every flight of such a plan as a loss
      row.flights += run.flight.flights;
      row.losses += run.flight.flights;
    }
    row.unflyable_tracking_error =
        std::max(row.unflyable_tracking_error, run.flight.max_tracking_error);
  }
}

// OMPL's benchmark with its experiment open, so process 0 can log every process's runs.
class ShardedBenchmark : public ompl::tools::Benchmark {
 public:
  using Benchmark::Benchmark;
  CompleteExperiment& experiment() { return exp_; }
};

// Plans every method on this process's repetitions through one ompl::tools::Benchmark (so the
// runs also come out as an OMPL benchmark log), each run seeded from opt.seed and its
// repetition; solved(run, waypoints) completes the record of each solved run (flights). The
// state across OMPL's three callbacks lives here; an exception inside them is kept and rethrown
// after the benchmark (OMPL's benchmark would log and swallow it).
using SolvedFn = std::function<void(RunRecord&, const std::vector<Waypoint>&)>;
class OwnedRuns {
 public:
  OwnedRuns(PlanningProblem& problem, const Scene& scene, const std::vector<std::string>& methods,
            const std::vector<std::string>& reasons, const std::vector<int>& reps,
            const PlanOptions& opt, const SolvedFn& solved)
      : problem_(problem),
        scene_(scene),
        methods_(methods),
        reasons_(reasons),
        reps_(reps),
        opt_(opt),
        solved_(solved),
        context_(problem.spaceTimeContext()) {}

  // A planner per method, named "<planner>_<method>", on the bench with the three callbacks.
  void addTo(ShardedBenchmark& bench) {
    og::SimpleSetup& ss = problem_.setup();
    for (std::size_t m = 0; m < methods_.size(); ++m) {
      ob::PlannerPtr planner =
          scenePlanner(scene_, ss.getSpaceInformation(), problem_.spaceTimeContext());
      planner->setName(scene_.planner + "_" + methods_[m]);
      index_[planner->getName()] = m;
      bench.addPlanner(planner);
    }
    bench.setPlannerSwitchEvent([this](const ob::PlannerPtr& p) {
      current_ = index_.at(p->getName());
      next_ = 0;
      problem_.useField(current_);
    });
    bench.setPreRunEvent([this](const ob::PlannerPtr& p) { beginRun(*p); });
    bench.setPostRunEvent([this](const ob::PlannerPtr& p,
                                 ompl::tools::Benchmark::RunProperties& run) { endRun(*p, run); });
  }

  // Rethrows a kept exception (from the last run's flights' checks too); else the records.
  std::vector<RunRecord> take() {
    keepFault();
    if (error_)
      std::rethrow_exception(error_);
    return std::move(records_);
  }

 private:
  void beginRun(ob::Planner& p) {
    records_.push_back({});
    records_.back().method = current_;
    records_.back().rep = reps_.at(next_++);
    const std::uint32_t planner_seed = problem_.beginRun(runSeed(opt_.seed, records_.back().rep));
    if (auto* r = dynamic_cast<Reseedable*>(&p))
      r->reseed(planner_seed);
  }

  // An exception in a check: the planner stopped through its termination condition.
  void keepFault() {
    if (std::exception_ptr fault = takeQueryFault(*problem_.setup().getSpaceInformation());
        fault && !error_)
      error_ = fault;
  }

  void endRun(const ob::Planner& p, ompl::tools::Benchmark::RunProperties& run) {
    RunRecord& rec = records_.back();
    countRun(rec, p, run);
    const std::string label = "plan: " + methods_[current_] + " run " +
                              std::to_string(rec.rep + 1) + "/" +
                              std::to_string(scene_.repetitions);
    keepFault();
    const ob::ProblemDefinitionPtr& pdef = problem_.setup().getProblemDefinition();
    if (!pdef->hasExactSolution()) {
      if (opt_.progress)
        opt_.progress(label + ": not solved" +
                      (reasons_[current_].empty() ? "" : " (" + reasons_[current_] + ")"));
      rec.properties = run;
      return;
    }
    og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
    shortcutPath(path, context_ ? &*context_ : nullptr);
    keepFault();
    try {
      if (!error_)
        solved_(rec, problem_.waypoints(path));
    } catch (...) {
      error_ = std::current_exception();  // rethrown by take()
    }
    logFlight(rec, run);
    rec.properties = run;
    if (opt_.progress && !error_)
      opt_.progress(label + ": " + solvedLine(rec));
  }

  // The run's time, iterations and checks, in the record and in OMPL's properties.
  void countRun(RunRecord& rec, const ob::Planner& p, ompl::tools::Benchmark::RunProperties& run) {
    rec.seconds = std::stod(run["time REAL"]);
    rec.iterations = dynamic_cast<const IterationBudgeted&>(p).iterations();
    rec.time_limited = scene_.plan_iterations > 0 && rec.iterations < scene_.plan_iterations &&
                       rec.seconds >= 0.99 * kIterationTimeLimit;
    run["budget iterations INTEGER"] = std::to_string(rec.iterations);
    rec.state_checks = static_cast<double>(problem_.stateChecks());
    rec.motion_checks = static_cast<double>(problem_.motionChecks());
    run["validity checks INTEGER"] = std::to_string(static_cast<std::uint64_t>(rec.state_checks));
    run["motion checks INTEGER"] = std::to_string(static_cast<std::uint64_t>(rec.motion_checks));
  }

  static void logFlight(const RunRecord& rec, ompl::tools::Benchmark::RunProperties& run) {
    run["flown path length REAL"] = std::to_string(rec.length);
    run["arrival time REAL"] = std::to_string(rec.arrival);
    run["max tracking error REAL"] = std::to_string(rec.flight.max_tracking_error);
    run["flights INTEGER"] = std::to_string(rec.flight.flights);
    run["loss of separation flights INTEGER"] = std::to_string(rec.flight.losses);
  }

  static std::string solvedLine(const RunRecord& rec) {
    std::string what = "length " + std::to_string(std::lround(rec.length)) + " m, arrival " +
                       std::to_string(std::lround(rec.arrival)) + " s, ";
    return what + (rec.flyable ? std::to_string(rec.flight.losses) + "/" +
                                     std::to_string(rec.flight.flights) + " flights lost separation"
                               : "not flyable (tracking error " +
                                     std::to_string(rec.flight.max_tracking_error) + " m)");
  }

  PlanningProblem& problem_;
  const Scene& scene_;
  const std::vector<std::string>& methods_;
  const std::vector<std::string>& reasons_;
  const std::vector<int>& reps_;
  const PlanOptions& opt_;
  const SolvedFn& solved_;
  const std::optional<SpaceTimeContext> context_;
  std::map<std::string, std::size_t> index_;
  std::vector<RunRecord> records_;
  std::size_t current_ = 0;
  std::size_t next_ = 0;  // into reps_
  std::exception_ptr error_;
};

// Plans every method on this process's repetitions (rep % processes == rank) through the bench
// and returns this process's run records, with the progress data OMPL logged for them.
std::vector<RunRecord> planOwned(PlanningProblem& problem, ShardedBenchmark& bench,
                                 const Scene& scene, const std::vector<std::string>& methods,
                                 const std::vector<std::string>& reasons,
                                 const std::vector<int>& reps, const PlanOptions& opt,
                                 const SolvedFn& solved) {
  OwnedRuns runs(problem, scene, methods, reasons, reps, opt, solved);
  runs.addTo(bench);
  if (!reps.empty()) {
    const double seconds = scene.plan_iterations > 0 ? kIterationTimeLimit : scene.plan_time;
    ompl::tools::Benchmark::Request request(seconds, 4096.0, static_cast<unsigned>(reps.size()),
                                            0.05, false, false, false);
    bench.benchmark(request);
  }
  std::vector<RunRecord> records = runs.take();
  // Runs OMPL logged, with their progress data, in the records' order (planner, then run).
  std::size_t k = 0;
  for (const auto& planner : bench.experiment().planners) {
    for (std::size_t r = 0; r < planner.runs.size() && k < records.size(); ++r, ++k) {
      if (r < planner.runsProgressData.size())
        records[k].progress = planner.runsProgressData[r];
    }
  }
  return records;
}

// The sample standard deviation of n values from their sum and sum of squares (0 for n <= 1).
double sampleSd(double sum, double sum_sq, double n) {
  const double mean = sum / n;
  return n > 1 ? std::sqrt(std::max(0.0, (sum_sq - n * mean * mean) / (n - 1.0))) : 0.0;
}

// The nearest-rank quantile q of sorted values (0 when empty).
double quantileOf(const std::vector<double>& sorted, double q) {
  if (sorted.empty())
    return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

// A closed-loop scene's "<method>+cl" row from the closed-loop flights of the method's first
// solved plan, and the open-loop row's mean flown arrival over its runs.
MethodResult closedLoopRow(MethodResult& open, const std::vector<RunRecord>& runs,
                           const ClosedLoopSummary& all) {
  MethodResult cl;
  cl.method = open.method + "+cl";
  cl.generator = open.generator;
  cl.closed_loop = open.closed_loop = true;
  cl.reason = open.reason;
  cl.space_area_mean = open.space_area_mean;
  cl.runs = open.runs;
  cl.solved = open.solved;
  double open_arrival = 0.0;
  for (const RunRecord& run : runs)
    open_arrival += run.solved ? run.flight.duration : 0.0;
  open.flown_arrival_mean = open.solved > 0 ? open_arrival / open.solved : 0.0;
  const double n = static_cast<double>(all.flights);
  cl.flights = all.flights;
  cl.losses = all.losses;
  cl.los_rate = all.flights > 0 ? all.losses / n : 0.0;
  cl.los_upper95 = wilsonUpper95(all.losses, all.flights);
  cl.min_distance = all.min_distance;
  cl.max_tracking_error = all.max_tracking_error;
  cl.untracked = all.untracked;
  if (all.flights > 0) {
    cl.arrival_time_mean = cl.flown_arrival_mean = all.arrival_sum / n;
    cl.arrival_time_std = sampleSd(all.arrival_sum, all.arrival_sq, n);
    cl.path_length_mean = all.length_sum / n;
    cl.replans_mean = static_cast<double>(all.replans) / n;
    cl.adopted_mean = static_cast<double>(all.adopted) / n;
  }
  cl.triggered = all.triggered;
  cl.stuck = all.stuck;
  cl.refused = all.refused;
  cl.replan_ms = all.latency_ms;
  std::sort(cl.replan_ms.begin(), cl.replan_ms.end());
  cl.replan_ms_p50 = quantileOf(cl.replan_ms, 0.5);
  cl.replan_ms_p99 = quantileOf(cl.replan_ms, 0.99);
  cl.replan_ms_max = cl.replan_ms.empty() ? 0.0 : cl.replan_ms.back();
  cl.coverage_checked = all.checked;
  cl.coverage = all.checked > 0 ? static_cast<double>(all.covered) / all.checked : 0.0;
  return cl;
}

double spacesBytes(const std::vector<PlacedObstacle>& obstacles, std::size_t slices,
                   std::size_t methods, bool risky) {
  // Per obstacle and slice: its visible samples (two doubles a point), and per method row (a risk
  // scene has two) a space of up to 2 KiB in three copies: the row's, the runner's and the
  // collision field's (its tubes and grids; docs/scale.md measures what they take).
  double samples = 0.0, spaces = 0.0;
  for (const PlacedObstacle& o : obstacles) {
    const double n = o.instance->moving() ? static_cast<double>(slices) : 1.0;
    samples += 16.0 * o.spec.visible * n;
    spaces += n;
  }
  return samples + static_cast<double>(methods) * (risky ? 2.0 : 1.0) * spaces * 3.0 * 2048.0;
}

// Method m's space of obstacle i at scene time t as generated, scaled by its certificate.
ObstacleSpace certified(ObstacleSpace space, const GeneratorSet& generators, std::size_t m,
                        std::size_t i, double alpha, double t) {
  const double scale = generators.scale(m, i, alpha, t);
  return scale != 1.0 ? space.scaled(scale) : space;
}

// Method m's space of obstacle i at one slice, scaled by its certificate; a generator's refusal
// is rethrown naming the obstacle, method and time.
ObstacleSpace sliceSpace(const std::string& method, const GeneratorSet& generators, std::size_t m,
                         std::size_t i, const PointMatrix& visible, double t, double alpha) {
  try {
    return certified(generators.at(m, i).generateSpace(Samples(visible), alpha), generators, m, i,
                     alpha, t);
  } catch (const InvalidInput& e) {  // a model that does not fit, a count it refuses
    std::ostringstream where;
    where << generators.obstacleName(i) << ", method " << method << ", scene time " << t
          << " s: " << e.what();
    throw InvalidInput(where.str());
  }
}

// Everything a scene's planning run needs before it plans, checked at the edge.
void checkScene(const Scene& scene, const PlanOptions& opt) {
  if (opt.methods.empty())
    throw InvalidInput("plan: no methods given");
  requireKnownMethods(scene.registry(), opt.methods);  // before any work
  if (const std::string why = cullMismatch(scene); !why.empty())
    throw InvalidInput(scene.path + ": spaces.cull: " + why);
  if (const std::string why = leavingMismatch(scene); !why.empty())
    throw InvalidInput(scene.path + ": " + why);  // plan --risk and --closed-loop come here
}

// One scene's run under way: what its stages share.
struct SceneRun {
  SceneRun(const Scene& s, const PlanOptions& o)
      : scene(s),
        opt(o),
        reps(o.repetitions > 0 ? o.repetitions : s.repetitions),
        episodes(o.episodes >= 0 ? o.episodes : s.episodes),
        risky(s.risk > 0.0),
        obstacles(placeObstacles(s)),
        generators(s.registry(), o.methods, obstacles, s.path, o.options),  // fail early
        workers(resolveThreads(o.threads), o.worker_start),
        reach(s.spaces.cull == Cull::reachable ? std::optional<ReachableRegion>(s) : std::nullopt),
        flight(flightConfig(s)) {}
  void say(const std::string& line) const {
    if (opt.progress)
      opt.progress(line);
  }

  const Scene& scene;
  const PlanOptions& opt;
  int reps, episodes;
  bool risky;
  std::vector<PlacedObstacle> obstacles;
  GeneratorSet generators;
  Workers workers;
  std::optional<ReachableRegion> reach;
  FlightConfig flight;                              // the scene's flights' settings
  std::vector<std::vector<MovingObstacle>> spaces;  // per row
  std::vector<std::string> labels, reasons;         // per row
  std::vector<std::vector<ObstacleTrack>> tracks;   // the flights' true tracks
  std::vector<TrackPool> pools;                     // closed loop: the predictor's
};

// Method m's rows (two for a risk budget) with their spaces, timed.
std::vector<MethodResult> methodRows(SceneRun& run, const PlanReport& report, std::size_t m) {
  const auto began = std::chrono::steady_clock::now();
  std::vector<MethodResult> rows;
  const std::string& method = run.opt.methods[m];
  if (run.risky) {
    rows = riskRows(run.scene, method, run.generators, m, run.obstacles, report.visible,
                    report.times, run.opt.seed);
  } else {
    rows.push_back(buildSpaces(method, run.generators, m, report.visible, report.times,
                               run.scene.alpha, run.workers, run.reach ? &*run.reach : nullptr,
                               run.scene.spaces.batch));
  }
  const double spaces_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  for (MethodResult& row : rows) {
    row.generator = method;
    row.spaces_s = spaces_s;
  }
  return rows;
}

// Every method's rows and spaces into the report and the run.
void buildRows(SceneRun& run, PlanReport& report) {
  for (std::size_t m = 0; m < run.opt.methods.size(); ++m) {
    for (MethodResult& row : methodRows(run, report, m)) {
      run.spaces.push_back(row.spaces);
      run.labels.push_back(row.method);
      std::size_t built = 0;
      for (const MovingObstacle& mo : row.spaces)
        built += mo.spaces.size();
      run.say("plan: " + row.method + " obstacle spaces built (" +
              std::to_string(built - row.culled) +
              (run.reach ? ", " + std::to_string(row.culled) + " culled" : std::string()) + ")");
      report.rows.push_back(std::move(row));
    }
  }
}

// A method whose space holds the start (or the goal at every slice) leaves no run a chance.
void blockedReasons(SceneRun& run, PlanningProblem& problem, PlanReport& report) {
  for (std::size_t m = 0; m < run.labels.size(); ++m) {
    problem.useField(m);
    run.reasons.push_back(problem.blockedEndpoint());
    report.rows[m].reason = run.reasons.back();
    if (!run.reasons.back().empty())
      run.say("plan: " + run.labels[m] + ": " + run.reasons.back());
  }
  problem.useField(0);
}

// Completes a solved run's record: its flyable plan flown on the true tracks (a risk budget is
// validated on fresh true tracks for every flight of every plan).
void flyRun(const SceneRun& run, const PlanningProblem& problem, bool moving, RunRecord& rec,
            const std::vector<Waypoint>& planned) {
  rec.plan = flyable(planned, run.scene, problem);
  rec.flight = flyPlan(
      rec.plan,
      run.risky ? realiseTruths(run.scene, run.obstacles, run.episodes,
                                scenarios::streamSeed("plan/risk-truth", run.opt.seed, rec.method,
                                                      static_cast<std::uint64_t>(rec.rep)))
                : run.tracks,
      run.flight, run.workers);
  const bool flown = rec.flight.flights > 0;
  rec.solved = true;
  rec.length = flown ? rec.flight.length : planarLength(rec.plan);
  rec.arrival = moving || !flown ? rec.plan.back().t : rec.flight.duration;
  rec.flyable = rec.flight.max_tracking_error <= kTrackingLimit * run.scene.separation;
}

// Job m * reps + r: row m's run of repetition r, on the process that owns r (OMPL's benchmark
// runs this process's repetitions); process 0 gets every run, the others none.
std::vector<RunRecord> planRuns(const SceneRun& run, PlanningProblem& problem,
                                ShardedBenchmark& bench, bool moving) {
  const Cluster& cluster = orLocal(run.opt.sharding.cluster);
  const int reps = run.reps;
  JobTable table;
  table.name = "plan";
  table.jobs = static_cast<int>(run.labels.size()) * reps;
  table.owner = {[reps](int job) { return job % reps; }};
  std::vector<int> owned;
  for (int r = 0; r < reps; ++r) {
    if (table.owner.owns(cluster, r))
      owned.push_back(r);
  }
  Scene logged = run.scene;
  logged.repetitions = reps;
  const SolvedFn fly = [&](RunRecord& rec, const std::vector<Waypoint>& planned) {
    flyRun(run, problem, moving, rec, planned);
  };
  return gatherJobs<RunRecord>(table, cluster, [&] {
    std::vector<std::pair<int, RunRecord>> mine;
    for (RunRecord& rec :
         planOwned(problem, bench, logged, run.labels, run.reasons, owned, run.opt, fly))
      mine.emplace_back(static_cast<int>(rec.method) * reps + rec.rep, std::move(rec));
    return mine;
  });
}

// Every run folded into its row, and OMPL's log given every process's runs.
void foldRuns(const SceneRun& run, const std::vector<RunRecord>& runs, ShardedBenchmark& bench,
              PlanReport& report) {
  const auto reps = static_cast<std::size_t>(run.reps);
  std::vector<RunTotals> totals(report.rows.size());
  auto& planners = bench.experiment().planners;
  for (std::size_t m = 0; m < report.rows.size(); ++m) {
    if (m < planners.size()) {
      planners[m].runs.clear();
      planners[m].runsProgressData.clear();
    }
    for (std::size_t r = 0; r < reps; ++r) {
      const RunRecord& rec = runs[m * reps + r];
      foldRun(report.rows[m], totals[m], rec, run.risky);
      if (m < planners.size()) {
        planners[m].runs.push_back(rec.properties);
        planners[m].runsProgressData.push_back(rec.progress);
      }
    }
    summarise(report.rows[m], totals[m]);
    // OMPL logs a progress section when the list is not empty: only for planners that report.
    if (m < planners.size() &&
        std::all_of(planners[m].runsProgressData.begin(), planners[m].runsProgressData.end(),
                    [](const auto& p) { return p.empty(); }))
      planners[m].runsProgressData.clear();
  }
}

// Row m's "<method>+cl" row: closed-loop flights from its first solved plan that it could fly,
// with the same observation noise and planner seeds for every method.
MethodResult closedLoopOf(const SceneRun& run, const std::vector<RunRecord>& runs, std::size_t m,
                          PlanReport& report) {
  const auto first =
      runs.begin() + static_cast<std::ptrdiff_t>(m * static_cast<std::size_t>(run.reps));
  const std::vector<RunRecord> own(first, first + run.reps);
  const auto solved = std::find_if(own.begin(), own.end(),
                                   [](const RunRecord& r) { return r.solved && r.flyable; });
  const ClosedLoopContext context{&run.scene, &run.generators, m, &run.spaces[m], &run.pools};
  ClosedLoopSummary flown;
  const std::uint64_t seed = scenarios::streamSeed("closed/plan", run.opt.seed);
  if (solved != own.end()) {
    flown = flyClosedLoops(context, solved->plan, run.tracks, seed, run.workers);
    run.say("plan: " + run.labels[m] + ": closed loop from run " + std::to_string(solved->rep + 1) +
            ": " + std::to_string(flown.losses) + "/" + std::to_string(flown.flights) +
            " flights lost separation, " + std::to_string(flown.replans) + " replans");
  }
  MethodResult cl = closedLoopRow(report.rows[m], own, flown);
  if (run.opt.flown_tracks && !run.tracks.empty() && solved != own.end()) {
    // The viewer's flight: the first flight again, recorded tick by tick.
    std::vector<Waypoint> track, final_plan;
    flyClosedLoop(context, solved->plan, run.tracks.front(),
                  scenarios::streamSeed("closed/flight", seed, 0), &cl.closed_record, &track,
                  &final_plan);
    cl.paths.push_back(std::move(final_plan));
    cl.flown.push_back(std::move(track));
  }
  return cl;
}

// With flown_tracks: every row's plans flown again on the first true tracks, tick by tick.
void recordFlights(const SceneRun& run, PlanReport& report) {
  if (!run.opt.flown_tracks || run.tracks.empty())
    return;
  for (MethodResult& row : report.rows) {
    if (!row.flown.empty())
      continue;  // a closed-loop row's recorded flight
    for (const std::vector<Waypoint>& plan : row.paths) {
      std::vector<Waypoint> track;
      flyEpisode(plan, run.tracks.front(), run.flight, &track);
      row.flown.push_back(std::move(track));
    }
  }
}

}  // namespace

PlanReport runScene(const Scene& scene, const PlanOptions& opt) {
  checkScene(scene, opt);
  SceneRun run(scene, opt);
  PlanReport report;
  report.scene = scene;
  report.moving = scene.moving();
  report.times = report.moving ? scene.sliceTimes() : std::vector<double>{0.0};
  requireMemory(spacesBytes(run.obstacles, report.times.size(), opt.methods.size(), run.risky),
                scene.path + ": visible samples, obstacle spaces and collision fields");
  report.visible = drawVisible(run.obstacles, report.times, opt.seed);
  buildRows(run, report);
  run.tracks = realiseTruths(scene, run.obstacles, run.episodes, opt.seed);
  report.example_tracks.assign(
      run.tracks.begin(),
      run.tracks.begin() + std::min<std::ptrdiff_t>(std::ssize(run.tracks), 20));
  if (scene.closedLoop())  // the predictor's pools, the same for every method
    run.pools = makeTrackPools(scene, run.obstacles, opt.seed);
  const std::unique_ptr<PlanningProblem> problem =
      makePlanningProblem(run.risky ? planningScene(scene) : scene, run.spaces);
  blockedReasons(run, *problem, report);
  ShardedBenchmark bench(problem->setup(), scene.name);
  const std::vector<RunRecord> runs = planRuns(run, *problem, bench, report.moving);
  if (!orLocal(opt.sharding.cluster).root())
    return report;  // process 0 alone reports
  foldRuns(run, runs, bench, report);
  if (scene.closedLoop()) {
    const std::size_t methods = report.rows.size();
    for (std::size_t m = 0; m < methods; ++m)
      report.rows.push_back(closedLoopOf(run, runs, m, report));
  }
  recordFlights(run, report);
  std::ostringstream log;
  bench.saveResultsToStream(log);
  report.ompl_log = log.str();
  return report;
}

std::vector<Waypoint> flyable(const std::vector<Waypoint>& plan, const Scene& scene,
                              const PlanningProblem& problem) {
  if (!problem.spaceTime() || scene.fixedWing())
    return plan;  // Dubins curves and rest-to-rest timing are flyable as they come
  // A replan is flown from its approach, its corners blended, or not at all.
  std::vector<Waypoint> from;
  if (scene.approach)
    from.push_back({*scene.approach, 0.0});
  from.insert(from.end(), plan.begin(), plan.end());
  if (!scene.approach && plan.size() < 3)
    return plan;
  const double accel = kProfileAccelShare * scene.acceleration;
  const std::optional<std::vector<Waypoint>> blended =
      blendCorners(withoutSteadyWaypoints(from), accel, scene.control_step);
  if (blended && problem.pathFree(*blended, chordStray(accel, scene.control_step)))
    return *blended;
  return scene.approach ? std::vector<Waypoint>{} : plan;
}

PointMatrix PlacedObstacle::toWorld(const PointMatrix& local) const {
  const Eigen::Matrix2d R = Eigen::Rotation2D<double>(spec.rotation).toRotationMatrix();
  PointMatrix out = (local.rowwise() - instance->anchor().transpose()) * R.transpose();
  out.rowwise() += spec.position.transpose();
  return out;
}

std::vector<PlacedObstacle> placeObstacles(const Scene& scene) {
  std::vector<PlacedObstacle> out;
  for (const SceneObstacle& o : scene.obstacles) {
    out.push_back({o, o.built ? o.built : scenarios::makeFamily(o.family)->instance(o.instance)});
  }
  return out;
}

std::vector<std::vector<PointMatrix>> drawVisible(const std::vector<PlacedObstacle>& obstacles,
                                                  const std::vector<double>& times,
                                                  std::uint64_t seed) {
  std::vector<std::vector<PointMatrix>> out;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const PlacedObstacle& o = obstacles[i];
    const std::size_t slices = o.instance->moving() ? slicesUntil(times, o.spec.leaves) : 1;
    std::vector<PointMatrix> sets;
    for (std::size_t k = 0; k < slices; ++k) {
      scenarios::Rng rng(scenarios::streamSeed("plan/visible", seed, i, k));
      sets.push_back(
          o.toWorld(o.instance->sampleAt(o.spec.time_offset + times[k], o.spec.visible, rng)));
    }
    out.push_back(std::move(sets));
  }
  return out;
}

void requireKnownMethods(const GeneratorRegistry& registry,
                         const std::vector<std::string>& methods) {
  for (const std::string& m : methods) {
    if (!registry.contains(m))
      registry.make(m);  // throws InvalidInput naming the known ones
  }
}

GeneratorSet::GeneratorSet(const GeneratorRegistry& registry,
                           const std::vector<std::string>& methods,
                           const std::vector<PlacedObstacle>& obstacles,
                           const std::string& scene_path,
                           const std::map<std::string, MethodOptions>& options) {
  requireKnownMethods(registry, methods);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    time_offsets_.push_back(obstacles[i].spec.time_offset);
    names_.push_back((scene_path.empty() ? "" : scene_path + ": ") + "obstacles[" +
                     std::to_string(i) + "] (" + obstacles[i].spec.family + ")");
  }
  SceneGenerators made(registry);
  const MethodOptions none;
  for (const std::string& method : methods) {
    const auto given = options.find(method);
    const MethodOptions& method_options = given == options.end() ? none : given->second;
    std::vector<GeneratorPtr> row;
    std::vector<std::optional<scenarios::Certificate>> certs;
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const SceneObstacle& o = obstacles[i].spec;
      GeneratorPtr shared = made.shared(method, o, method_options);
      const Generator& g = *shared;
      if (o.visible < g.minSamples() || (g.maxSamples() > 0 && o.visible > g.maxSamples())) {
        throw InvalidInput(names_[i] + ": visible: " + std::to_string(o.visible) +
                           " is outside the " + std::to_string(g.minSamples()) + " to " +
                           std::to_string(g.maxSamples()) + " samples method " + method +
                           " accepts (" + g.identity().text() + ")");
      }
      row.push_back(std::move(shared));
      const auto cert = o.certificates.find(method);
      try {  // checked at load too; the method's options may differ here
        if (cert != o.certificates.end())
          cert->second.requireFor(g.identity(), o.visible);
      } catch (const InvalidInput& e) {
        throw InvalidInput(names_[i] + ", method " + method + ": " + e.what());
      }
      certs.push_back(cert == o.certificates.end()
                          ? std::nullopt
                          : std::optional<scenarios::Certificate>(cert->second));
    }
    generators_.push_back(std::move(row));
    certificates_.push_back(std::move(certs));
  }
  built_ = made.size();
}

double GeneratorSet::scale(std::size_t m, std::size_t i, double alpha, double t) const {
  const std::optional<scenarios::Certificate>& cert = certificates_.at(m).at(i);
  return cert ? cert->scaleAt(alpha, time_offsets_.at(i) + t) : 1.0;
}

std::string GeneratorSet::obstacleName(std::size_t i) const {
  return names_.at(i);
}

const Generator& GeneratorSet::at(std::size_t m, std::size_t i) const {
  return *generators_.at(m).at(i);
}

namespace {

// Sets a batching generator gets in one call (nn's batched forward pass; docs/performance.md).
constexpr std::size_t kSpaceBatch = 256;

// Every generated slice of the obstacles whose generator batches, per generator in obstacle and
// slice order, kSpaceBatch sets a call, scaled by their certificates into spaces.
void batchSpaces(const std::string& method, const GeneratorSet& generators, std::size_t m,
                 const std::vector<std::vector<PointMatrix>>& visible,
                 const std::vector<double>& times, double alpha,
                 const std::vector<std::vector<bool>>& generated,
                 std::vector<MovingObstacle>& spaces) {
  using Slot = std::pair<std::size_t, std::size_t>;  // obstacle, slice
  std::vector<std::pair<const Generator*, std::vector<Slot>>> groups;
  for (std::size_t i = 0; i < visible.size(); ++i) {
    const Generator* g = &generators.at(m, i);
    if (!g->batches())
      continue;
    auto it =
        std::find_if(groups.begin(), groups.end(), [g](const auto& e) { return e.first == g; });
    if (it == groups.end())
      it = groups.insert(groups.end(), {g, {}});
    for (std::size_t k = 0; k < visible[i].size(); ++k)
      if (generated[i][k])
        it->second.emplace_back(i, k);
  }
  for (const auto& [g, slots] : groups) {
    for (std::size_t begin = 0; begin < slots.size(); begin += kSpaceBatch) {
      const std::size_t end = std::min(slots.size(), begin + kSpaceBatch);
      std::vector<ObstacleSpace> out;
      try {
        std::vector<Samples> sets;
        sets.reserve(end - begin);
        std::vector<const Samples*> pointers;
        for (std::size_t j = begin; j < end; ++j)
          pointers.push_back(&sets.emplace_back(visible[slots[j].first][slots[j].second]));
        out = g->generateSpaces(pointers, alpha);
      } catch (const InvalidInput&) {  // one set at a time names the obstacle and slice refused
        for (std::size_t j = begin; j < end; ++j) {
          const auto [i, k] = slots[j];
          sliceSpace(method, generators, m, i, visible[i][k], times[k], alpha);
        }
        throw;
      }
      for (std::size_t j = begin; j < end; ++j) {
        const auto [i, k] = slots[j];
        spaces[i].spaces[k] =
            certified(std::move(out[j - begin]), generators, m, i, alpha, times[k]);
      }
    }
  }
}

// Refuses a generated space outside the bound reachable culling assumed for it (reach.hpp).
void requireWithinBounds(const std::string& method, const GeneratorSet& generators,
                         const std::vector<std::vector<Box>>& bounds,
                         const std::vector<std::vector<bool>>& generated,
                         const std::vector<MovingObstacle>& spaces) {
  for (std::size_t i = 0; i < spaces.size(); ++i) {
    for (std::size_t k = 0; k < spaces[i].spaces.size(); ++k) {
      const std::vector<ConvexPolygon>& parts = spaces[i].spaces[k].parts();
      const auto inside = [&](const ConvexPolygon& p) {
        return bounds[i][k].contains(boundingBox(p));
      };
      if (generated[i][k] && !std::all_of(parts.begin(), parts.end(), inside))
        throw InvalidInput(generators.obstacleName(i) + ", method " + method + ", scene time " +
                           std::to_string(spaces[i].times[k]) +
                           " s: the space lies outside the bound reachable culling assumes "
                           "(docs/scale.md); plan this scene without spaces.cull");
    }
  }
}

}  // namespace

MethodResult buildSpaces(const std::string& method, const GeneratorSet& generators, std::size_t m,
                         const std::vector<std::vector<PointMatrix>>& visible,
                         const std::vector<double>& times, double alpha, const Workers& workers,
                         const ReachableRegion* reach, bool batch) {
  MethodResult row;
  row.method = method;
  row.min_distance = std::numeric_limits<double>::infinity();
  row.spaces.resize(visible.size());
  std::vector<std::vector<Box>> bounds(visible.size());
  std::vector<std::vector<bool>> generated(visible.size());
  parallelFor(
      static_cast<int>(visible.size()), Workers(resolveThreads(workers.threads), workers.start),
      [&](int job) {
        const auto i = static_cast<std::size_t>(job);
        const std::size_t n = visible[i].size();
        if (reach != nullptr) {
          for (std::size_t k = 0; k < n; ++k)
            bounds[i].push_back(spaceBound(visible[i][k], generators.scale(m, i, alpha, times[k])));
          generated[i] = slicesToGenerate(
              bounds[i], {times.begin(), times.begin() + std::ssize(bounds[i])}, *reach);
        } else {
          generated[i].assign(n, true);
        }
        const bool later = batch && generators.at(m, i).batches();  // batchSpaces fills them in
        MovingObstacle& mo = row.spaces[i];
        if (n > 1 && n < times.size())  // it leaves (drawVisible): absent after its last slice
          mo.until = times[n - 1];
        for (std::size_t k = 0; k < n; ++k) {
          mo.times.push_back(times[k]);
          if (!generated[i][k] || later)
            mo.spaces.push_back(placeholderSpace(reach != nullptr ? bounds[i][k] : Box{}));
          else
            mo.spaces.push_back(
                sliceSpace(method, generators, m, i, visible[i][k], times[k], alpha));
        }
      });
  if (batch)
    batchSpaces(method, generators, m, visible, times, alpha, generated, row.spaces);
  if (reach != nullptr)
    requireWithinBounds(method, generators, bounds, generated, row.spaces);
  double area = 0.0;  // in obstacle and slice order, whatever the threads
  std::uint64_t count = 0;
  for (std::size_t i = 0; i < row.spaces.size(); ++i) {
    for (std::size_t k = 0; k < row.spaces[i].spaces.size(); ++k) {
      ++row.slices;
      if (!generated[i][k]) {
        ++row.culled;
        continue;
      }
      area += row.spaces[i].spaces[k].area();
      ++count;
    }
  }
  row.space_area_mean = area / static_cast<double>(std::max<std::uint64_t>(count, 1));
  return row;
}

Scene planningScene(const Scene& scene) {
  Scene out = scene;
  out.separation = scene.separation * (1.0 + kTrackingLimit);
  return out;
}

std::optional<std::vector<Waypoint>> planOnce(const Scene& scene,
                                              const std::vector<MovingObstacle>& spaces,
                                              std::uint64_t seed) {
  const std::unique_ptr<PlanningProblem> problem = makePlanningProblem(scene, {spaces});
  problem->useField(0);
  return planOn(*problem, scene, seed);
}

std::optional<std::vector<Waypoint>> planOn(PlanningProblem& problem, const Scene& scene,
                                            std::uint64_t seed) {
  if (!problem.blockedEndpoint().empty())
    return std::nullopt;
  og::SimpleSetup& ss = problem.setup();
  const std::optional<SpaceTimeContext> context = problem.spaceTimeContext();
  ob::PlannerPtr planner = scenePlanner(scene, ss.getSpaceInformation(), context);
  const std::uint32_t planner_seed = problem.beginRun(seed);
  if (auto* r = dynamic_cast<Reseedable*>(planner.get()))
    r->reseed(planner_seed);
  ss.setPlanner(planner);
  ss.solve(scene.plan_iterations > 0 ? kIterationTimeLimit : scene.plan_time);
  rethrowQueryFault(*ss.getSpaceInformation());  // an exception in a check, after the planner
  if (!ss.getProblemDefinition()->hasExactSolution())
    return std::nullopt;
  og::PathGeometric path(*ss.getProblemDefinition()->getSolutionPath()->as<og::PathGeometric>());
  shortcutPath(path, context ? &*context : nullptr);
  std::vector<Waypoint> plan = flyable(problem.waypoints(path), scene, problem);
  rethrowQueryFault(*ss.getSpaceInformation());
  if (plan.empty())
    return std::nullopt;  // a replan that cannot be flown from its approach
  return plan;
}

namespace {
// Each obstacle's base spaces (the generator at its track certificate's base alpha), per slice.
std::vector<MovingObstacle> baseSpaces(const GeneratorSet& generators, std::size_t m,
                                       const std::vector<const TrackCertificate*>& certs,
                                       const std::vector<std::vector<PointMatrix>>& visible,
                                       const std::vector<double>& times) {
  std::vector<MovingObstacle> out;
  for (std::size_t i = 0; i < visible.size(); ++i) {
    MovingObstacle mo;
    for (std::size_t k = 0; k < visible[i].size(); ++k) {
      mo.spaces.push_back(
          generators.at(m, i).generateSpace(Samples(visible[i][k]), certs[i]->base_alpha));
      mo.times.push_back(times[k]);
    }
    out.push_back(std::move(mo));
  }
  return out;
}

MethodResult levelRow(const std::string& label, const std::vector<MovingObstacle>& base,
                      const std::vector<const TrackCertificate*>& certs,
                      const std::vector<double>& levels, const std::string& allocation) {
  MethodResult row;
  row.method = label;
  row.min_distance = std::numeric_limits<double>::infinity();
  row.allocation = allocation;
  row.levels = levels;
  double area = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    row.spaces.push_back(atLevel(base[i], *certs[i], levels[i]));
    row.risk_spent += 1.0 - levels[i];
    for (const ObstacleSpace& s : row.spaces.back().spaces) {
      area += s.area();
      ++count;
    }
  }
  row.space_area_mean = area / std::max(count, 1);
  return row;
}
}  // namespace

std::vector<MethodResult> riskRows(const Scene& scene, const std::string& method,
                                   const GeneratorSet& generators, std::size_t m,
                                   const std::vector<PlacedObstacle>& obstacles,
                                   const std::vector<std::vector<PointMatrix>>& visible,
                                   const std::vector<double>& times, std::uint64_t seed) {
  std::vector<const TrackCertificate*> certs;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const SceneObstacle& o = obstacles[i].spec;
    if (!o.certificates.empty())
      throw InvalidInput(generators.obstacleName(i) +
                         ": a risk budget scales spaces by track certificates; coverage "
                         "certificates (certificates:) do not apply");
    const auto it = o.track_certificates.find(method);
    if (it == o.track_certificates.end())
      throw InvalidInput(generators.obstacleName(i) + ", method " + method +
                         ": a risk budget needs a track certificate (obspace certify-track; "
                         "scene key risk.certificates or plan --track-certificate)");
    certs.push_back(&it->second);
  }
  const std::vector<double> uniform = uniformLevels(obstacles.size(), scene.risk);
  for (std::size_t i = 0; i < certs.size(); ++i)
    certs[i]->scaleAt(uniform[i]);  // throws naming the K the level needs
  const std::vector<MovingObstacle> base = baseSpaces(generators, m, certs, visible, times);
  std::vector<MethodResult> rows;
  rows.push_back(levelRow(method, base, certs, uniform, allocationName(Allocation::uniform)));

  // The allocation plans on its own draw of the visible samples, so its levels are fixed before
  // the samples the rows plan with are seen.
  const std::uint64_t draw = scenarios::streamSeed("plan/risk-draw", seed);
  const std::vector<MovingObstacle> base_a =
      baseSpaces(generators, m, certs, drawVisible(obstacles, times, draw), times);
  const Scene planning = planningScene(scene);
  const RiskAllocation a =
      allocateRisk(planning, base_a, certs, scene.risk,
                   scene.risk_ladder.empty() ? defaultRiskLadder() : scene.risk_ladder,
                   scene.risk_rounds, scenarios::streamSeed("plan/risk", seed, m),
                   [&](const std::vector<MovingObstacle>& s, std::uint64_t run_seed) {
                     return planOnce(planning, s, run_seed);
                   });
  rows.push_back(
      levelRow(method + "+alloc", base, certs, a.levels, allocationName(Allocation::allocated)));
  rows.back().allocation_rounds = a.rounds;
  rows.back().allocation_arrivals = a.arrivals;
  return rows;
}

FlightConfig flightConfig(const Scene& scene) {
  FlightConfig flight;
  flight.fixed_wing = scene.fixedWing();
  if (flight.fixed_wing) {
    flight.min_speed = scene.min_speed;
    flight.max_speed = scene.speed;
    flight.max_turn_rate = scene.speed / scene.turn_radius;
    flight.lookahead = kLookaheadShare * scene.planTurnRadius() / scene.speed;
  }
  flight.separation = scene.separation;
  flight.acceleration = scene.acceleration;
  flight.step = scene.control_step;
  flight.goal_tolerance = scene.goal_tolerance;
  return flight;
}

std::pair<double, double> trackSpan(const Scene& scene) {
  return {trackStep(scene.slice), scene.horizon + flightConfig(scene).settle + 1.0};
}

std::vector<ObstacleTrack> realiseTracks(const PlacedObstacle& o, int n, double dt, double end,
                                         scenarios::Rng& rng) {
  std::vector<double> times;
  if (o.instance->moving()) {
    for (double t = 0.0; t <= end; t += dt) {
      times.push_back(o.spec.time_offset + t);
      if (t >= o.spec.leaves)
        break;  // it left: the track ends at the first step at or after its leaving
    }
  } else {
    times.push_back(0.0);
  }
  std::vector<PointMatrix> world;
  for (const PointMatrix& m : o.instance->realise(times, n, rng))
    world.push_back(o.toWorld(m));
  std::vector<ObstacleTrack> out(static_cast<std::size_t>(n));
  for (int e = 0; e < n; ++e) {
    ObstacleTrack& tr = out[static_cast<std::size_t>(e)];
    tr.dt = dt;
    tr.until = o.spec.leaves;
    for (const PointMatrix& m : world)
      tr.positions.emplace_back(m.row(e).transpose());
  }
  return out;
}

std::vector<std::vector<ObstacleTrack>> realiseTruths(const Scene& scene,
                                                      const std::vector<PlacedObstacle>& obstacles,
                                                      int episodes, std::uint64_t seed) {
  const auto [track_dt, track_end] = trackSpan(scene);
  // Each episode's track of each obstacle, and the realised positions on the way (2x).
  double points = 0.0;
  for (const PlacedObstacle& o : obstacles)
    points += o.instance->moving() ? std::floor(track_end / track_dt) + 1.0 : 1.0;
  requireMemory(2.0 * 16.0 * points * episodes, scene.path + ": episodes x obstacle tracks");
  std::vector<std::vector<ObstacleTrack>> tracks(static_cast<std::size_t>(episodes));
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    scenarios::Rng rng(scenarios::streamSeed("plan/truth", seed, i));
    std::vector<ObstacleTrack> realised =
        realiseTracks(obstacles[i], episodes, track_dt, track_end, rng);
    for (int e = 0; e < episodes; ++e)
      tracks[static_cast<std::size_t>(e)].push_back(
          std::move(realised[static_cast<std::size_t>(e)]));
  }
  return tracks;
}

FlightSummary flyPlan(const std::vector<Waypoint>& plan,
                      const std::vector<std::vector<ObstacleTrack>>& episodes,
                      const FlightConfig& config, const Workers& workers) {
  std::vector<FlightResult> results(episodes.size());
  parallelFor(static_cast<int>(episodes.size()), workers, [&](int e) {
    results[static_cast<std::size_t>(e)] =
        flyEpisode(plan, episodes[static_cast<std::size_t>(e)], config);
  });
  FlightSummary s;
  s.min_distance = std::numeric_limits<double>::infinity();
  if (!results.empty()) {
    s.length = results.front().length;
    s.duration = results.front().duration;
  }
  for (const FlightResult& f : results) {
    s.losses += f.loss;
    s.min_distance = std::min(s.min_distance, f.min_distance);
    s.max_tracking_error = std::max(s.max_tracking_error, f.max_tracking_error);
  }
  s.flights = results.size();
  return s;
}

namespace {

// The shortcut pass over an interpolated path's states s: the corners a shortcut makes must be
// flyable under the context's corner rule (when it has one).
class Shortcutter {
 public:
  Shortcutter(const std::vector<ob::State*>& s, const SpaceTimeContext* context)
      : s_(s),
        context_(context),
        rule_(context && context->corners ? &*context->corners : nullptr) {}

  bool ruled() const { return rule_ != nullptr; }

  // A shortcut from s[i] (out's last state) to s[j] makes corners at both its ends and shortens
  // the motions next to them, so the corners at their other ends are checked again.
  bool cornersFlyable(const std::vector<ob::State*>& out, std::size_t i, std::size_t j) const {
    if (out.size() == 1 && context_->approach) {  // the start's corner, from the approach
      const auto& [p, t] = *context_->approach;
      const SpaceTimeView& v = context_->view;
      if (!rule_->allows(p, t, v.xy(s_[i]), v.time(s_[i]), v.xy(s_[j]), v.time(s_[j])))
        return false;
    }
    if (out.size() >= 2) {
      const std::size_t b = legStart(out, out.size() - 2, s_[i]);
      if (!corner(out[b], s_[i], s_[j]))
        return false;
      if (b >= 1 && !corner(out[legStart(out, b - 1, out[b])], out[b], s_[i]))
        return false;
    }
    if (j + 1 < s_.size()) {
      const std::size_t e = legEnd(j);
      if (!corner(s_[i], s_[j], s_[e]))
        return false;
      if (e + 1 < s_.size() && !corner(s_[j], s_[e], s_[legEnd(e)]))
        return false;
    }
    return true;
  }

 private:
  // The velocity of the straight motion a -> b, and whether b -> c goes on at it.
  Point2 velocity(const ob::State* a, const ob::State* b) const {
    const SpaceTimeView& v = context_->view;
    return Point2((v.xy(b) - v.xy(a)) / (v.time(b) - v.time(a)));
  }
  bool steady(const ob::State* a, const ob::State* b, const ob::State* c) const {
    return goesOnSteadily(velocity(a, b), velocity(b, c));
  }
  bool corner(const ob::State* a, const ob::State* b, const ob::State* c) const {
    const SpaceTimeView& v = context_->view;
    return rule_->allows(v.xy(a), v.time(a), v.xy(b), v.time(b), v.xy(c), v.time(c));
  }
  // Where the straight motion that ends at `at` (after kept[k]) begins: an index into kept.
  std::size_t legStart(const std::vector<ob::State*>& kept, std::size_t k,
                       const ob::State* at) const {
    while (k > 0 && steady(kept[k - 1], kept[k], at))
      --k;
    return k;
  }
  // Where the straight motion from s[j] through s[j + 1] ends: an index into s.
  std::size_t legEnd(std::size_t j) const {
    std::size_t e = j + 1;
    while (e + 1 < s_.size() && steady(s_[j], s_[e], s_[e + 1]))
      ++e;
    return e;
  }

  const std::vector<ob::State*>& s_;
  const SpaceTimeContext* context_;
  const CornerRule* rule_;
};

}  // namespace

void shortcutPath(og::PathGeometric& path, const SpaceTimeContext* context) {
  if (path.getStateCount() < 3)
    return;
  const ob::SpaceInformationPtr& si = path.getSpaceInformation();
  path.interpolate(std::min<unsigned>(64, 4 * static_cast<unsigned>(path.getStateCount())));
  const auto& s = path.getStates();
  const Shortcutter cut(s, context);
  std::vector<ob::State*> out{s.front()};
  std::size_t i = 0;
  while (i + 1 < s.size()) {
    std::size_t j = s.size() - 1;
    for (; j > i + 1; --j) {
      if (!si->checkMotion(s[i], s[j]))
        continue;
      if (!cut.ruled() || cut.cornersFlyable(out, i, j))
        break;
    }
    out.push_back(s[j]);
    i = j;
  }
  og::PathGeometric shortened(si);
  for (const ob::State* st : out)
    shortened.append(st);
  path = shortened;
}

double planarLength(const std::vector<Waypoint>& w) {
  double len = 0.0;
  for (std::size_t k = 1; k < w.size(); ++k)
    len += (w[k].p - w[k - 1].p).norm();
  return len;
}

void summarise(MethodResult& row, const RunTotals& t) {
  const double n = row.solved;
  if (row.solved > 0) {
    row.path_length_mean = t.length / n;
    row.path_length_std = sampleSd(t.length, t.length_sq, n);
    row.arrival_time_mean = t.arrival / n;
    row.arrival_time_std = sampleSd(t.arrival, t.arrival_sq, n);
  }
  if (row.runs > 0) {
    row.plan_ms_mean = t.ms / row.runs;
    row.checks_per_second = t.checks_per_s / row.runs;
    row.motion_checks_per_second = t.motions_per_s / row.runs;
    row.iterations_mean = t.iterations / row.runs;
    row.state_checks_mean = t.state_checks / row.runs;
    row.motion_checks_mean = t.motion_checks / row.runs;
  }
  row.los_rate = row.flights > 0 ? static_cast<double>(row.losses) / row.flights : 0.0;
  row.los_upper95 = wilsonUpper95(row.losses, row.flights);
}

}  // namespace obspace::experiments
