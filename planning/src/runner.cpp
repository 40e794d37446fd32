#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/planning/collision.hpp>
#include <obspace/planning/runner.hpp>
#include <obspace/planning/spacetime.hpp>
#include <obspace/scenarios/family.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

namespace obspace::planning {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// OMPL's console messages go to stderr (the library never writes to stdout), warnings and
// errors only.
class StderrOutput final : public ompl::msg::OutputHandler {
 public:
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    if (level >= ompl::msg::LOG_WARN)
      std::cerr << "ompl: " << text << '\n';
  }
};

// Installs the handler for the lifetime of the guard.
class OutputGuard {
 public:
  OutputGuard() { ompl::msg::useOutputHandler(&handler_); }
  ~OutputGuard() { ompl::msg::restorePreviousOutputHandler(); }

 private:
  StderrOutput handler_;
};

// RealVectorStateSampler whose generator is seeded from the run's seed sequence.
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

struct Obstacle {
  SceneObstacle spec;
  scenarios::InstancePtr instance;
  bool moving = false;
};

// Instance coordinates to the world: rotate about the anchor, then move the anchor to position.
PointMatrix place(const SceneObstacle& o, const Point2& anchor, const PointMatrix& local) {
  const Eigen::Matrix2d R = Eigen::Rotation2D<double>(o.rotation).toRotationMatrix();
  PointMatrix out = (local.rowwise() - anchor.transpose()) * R.transpose();
  out.rowwise() += o.position.transpose();
  return out;
}

// A planner whose own random generator (goal bias, ...) is reseeded before each run, so runs do
// not depend on which planners were built before.
class Reseedable {
 public:
  virtual ~Reseedable() = default;
  virtual void reseed(std::uint32_t seed) = 0;
};

template <typename Planner>
class Seeded final : public Planner, public Reseedable {
 public:
  explicit Seeded(const ob::SpaceInformationPtr& si) : Planner(si) {}
  void reseed(std::uint32_t seed) override { this->rng_.setLocalSeed(seed); }
};

ob::PlannerPtr makePlanner(const std::string& name, const ob::SpaceInformationPtr& si) {
  if (name == "RRTConnect")
    return std::make_shared<Seeded<og::RRTConnect>>(si);
  if (name == "RRT")
    return std::make_shared<Seeded<og::RRT>>(si);
  if (name == "RRTstar")
    return std::make_shared<Seeded<og::RRTstar>>(si);
  throw InvalidInput("unknown planner '" + name + "' (known: RRT, RRTConnect, RRTstar)");
}

// Deterministic shortcutting: from each kept state, jump to the farthest later state that a
// straight motion reaches. (OMPL's PathSimplifier draws from a process-wide random sequence, so
// its result would depend on what ran before.)
void shortcut(og::PathGeometric& path, const ob::SpaceInformationPtr& si) {
  if (path.getStateCount() < 3)
    return;
  path.interpolate(std::min<unsigned>(64, 4 * static_cast<unsigned>(path.getStateCount())));
  const auto& s = path.getStates();
  og::PathGeometric out(si);
  out.append(s.front());
  std::size_t i = 0;
  while (i + 1 < s.size()) {
    std::size_t j = s.size() - 1;
    while (j > i + 1 && !si->checkMotion(s[i], s[j]))
      --j;
    out.append(s[j]);
    i = j;
  }
  path = out;
}

std::vector<Waypoint> waypoints(og::PathGeometric& path, bool moving, double speed) {
  std::vector<Point2> xy;
  std::vector<Waypoint> timed;
  for (const ob::State* st : path.getStates()) {
    const double* v = st->as<ob::RealVectorStateSpace::StateType>()->values;
    xy.emplace_back(v[0], v[1]);
    if (moving)
      timed.push_back({xy.back(), v[2]});
  }
  return moving ? timed : timeAtSpeed(xy, speed);
}

double planarLength(const std::vector<Waypoint>& w) {
  double len = 0.0;
  for (std::size_t k = 1; k < w.size(); ++k)
    len += (w[k].p - w[k - 1].p).norm();
  return len;
}

std::uint64_t runSeed(std::uint64_t seed, int rep) {
  return scenarios::streamSeed("plan/planner", seed, static_cast<std::uint64_t>(rep));
}

}  // namespace

PlanReport runScene(const Scene& scene, const PlanOptions& opt) {
  OutputGuard output;
  auto say = [&](const std::string& s) {
    if (opt.progress)
      opt.progress(s);
  };
  if (opt.methods.empty())
    throw InvalidInput("plan: no methods given");
  // Fail on an unknown method before any work.
  const std::vector<std::string> known = GeneratorRegistry::instance().names();
  for (const std::string& m : opt.methods) {
    if (std::find(known.begin(), known.end(), m) == known.end())
      makeGenerator(m);  // throws InvalidInput naming the known ones
  }
  const int reps = opt.repetitions > 0 ? opt.repetitions : scene.repetitions;
  const int episodes = opt.episodes >= 0 ? opt.episodes : scene.episodes;
  const int threads = std::max(1, opt.threads);

  PlanReport report;
  report.scene = scene;
  report.moving = scene.moving();
  report.times = report.moving ? scene.sliceTimes() : std::vector<double>{0.0};

  // Obstacles and their visible samples (one set per slice for a moving obstacle).
  std::vector<Obstacle> obstacles;
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const SceneObstacle& o = scene.obstacles[i];
    Obstacle ob{o, o.built ? o.built : scenarios::makeFamily(o.family)->instance(o.instance),
                false};
    ob.moving = ob.instance->moving();
    std::vector<PointMatrix> visible;
    const std::size_t slices = ob.moving ? report.times.size() : 1;
    for (std::size_t k = 0; k < slices; ++k) {
      scenarios::Rng rng(scenarios::streamSeed("plan/visible", opt.seed, i, k));
      visible.push_back(
          place(o, ob.instance->anchor(),
                ob.instance->sampleAt(o.time_offset + report.times[k], o.visible, rng)));
    }
    report.visible.push_back(std::move(visible));
    obstacles.push_back(std::move(ob));
  }

  // Every method's obstacle spaces.
  for (const std::string& method : opt.methods) {
    MethodResult row;
    row.method = method;
    row.min_distance = std::numeric_limits<double>::infinity();
    double area = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      GeneratorConfig config;
      config.nn_family = obstacles[i].spec.family;
      config.nn_model = obstacles[i].spec.model;
      const GeneratorPtr gen = makeGenerator(method, config);
      MovingObstacle mo;
      for (std::size_t k = 0; k < report.visible[i].size(); ++k) {
        mo.spaces.push_back(gen->generate(Samples(report.visible[i][k]), scene.alpha));
        mo.times.push_back(report.times[k]);
        area += mo.spaces.back().area();
        ++count;
      }
      row.spaces.push_back(std::move(mo));
    }
    row.space_area_mean = area / std::max(count, 1);
    say("plan: " + method + " obstacle spaces built (" + std::to_string(count) + ")");
    report.rows.push_back(std::move(row));
  }

  // True realisations for the flights: the same episodes for every method and plan.
  FlightConfig flight;
  flight.separation = scene.separation;
  flight.acceleration = scene.acceleration;
  flight.step = scene.control_step;
  flight.goal_tolerance = scene.goal_tolerance;
  const double track_dt = std::min(0.5, scene.slice / 2.0);
  const double track_end = scene.horizon + flight.settle + 1.0;
  std::vector<std::vector<ObstacleTrack>> tracks(static_cast<std::size_t>(episodes));
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    std::vector<double> times;
    if (o.moving) {
      for (double t = 0.0; t <= track_end; t += track_dt)
        times.push_back(o.spec.time_offset + t);
    } else {
      times.push_back(0.0);
    }
    scenarios::Rng rng(scenarios::streamSeed("plan/truth", opt.seed, i));
    const std::vector<PointMatrix> truth = o.instance->realise(times, episodes, rng);
    std::vector<PointMatrix> world;
    for (const PointMatrix& m : truth)
      world.push_back(place(o.spec, o.instance->anchor(), m));
    for (int e = 0; e < episodes; ++e) {
      ObstacleTrack tr;
      tr.dt = track_dt;
      for (const PointMatrix& m : world)
        tr.positions.emplace_back(m.row(e).transpose());
      tracks[static_cast<std::size_t>(e)].push_back(std::move(tr));
    }
  }
  for (int e = 0; e < std::min(episodes, 20); ++e)
    report.example_tracks.push_back(tracks[static_cast<std::size_t>(e)]);

  // The OMPL problem: one setup whose validity checker and motion validator switch to each
  // method's field when the benchmark switches planners.
  auto seeds = std::make_shared<SeedSequence>();
  std::vector<std::shared_ptr<const SpaceTimeField>> st_fields;
  std::vector<std::shared_ptr<const ObstacleField>> fields;
  for (const MethodResult& row : report.rows) {
    if (report.moving) {
      st_fields.push_back(std::make_shared<SpaceTimeField>(row.spaces, scene.separation,
                                                           scene.speed, scene.horizon));
    } else {
      std::vector<ConvexPolygon> polys;
      for (const MovingObstacle& mo : row.spaces)
        polys.push_back(mo.spaces.front());
      fields.push_back(std::make_shared<ObstacleField>(polys, scene.separation));
    }
  }
  ob::StateSpacePtr space;
  std::shared_ptr<SpaceTimeValidityChecker> st_checker;
  std::shared_ptr<SpaceTimeMotionValidator> st_motion;
  std::shared_ptr<FieldValidityChecker> checker;
  std::shared_ptr<SweptMotionValidator> motion;
  std::shared_ptr<SpaceTimeGoal> st_goal;
  if (report.moving) {
    space = std::make_shared<SpaceTimeStateSpace>(scene.x0, scene.x1, scene.y0, scene.y1,
                                                  scene.horizon, scene.speed);
    const Point2 start = scene.start, goal = scene.goal;
    space->setStateSamplerAllocator([seeds, start, goal](const ob::StateSpace* s) {
      return std::make_shared<SpaceTimeSampler>(s, start, goal, seeds->next());
    });
  } else {
    auto rv = std::make_shared<ob::RealVectorStateSpace>(2);
    ob::RealVectorBounds b(2);
    b.setLow(0, scene.x0), b.setHigh(0, scene.x1);
    b.setLow(1, scene.y0), b.setHigh(1, scene.y1);
    rv->setBounds(b);
    space = rv;
    space->setStateSamplerAllocator([seeds](const ob::StateSpace* s) {
      return std::make_shared<SeededSampler>(s, seeds->next());
    });
  }
  og::SimpleSetup ss(space);
  const ob::SpaceInformationPtr si = ss.getSpaceInformation();
  if (report.moving) {
    st_checker = std::make_shared<SpaceTimeValidityChecker>(si, st_fields.front());
    st_motion = std::make_shared<SpaceTimeMotionValidator>(si, st_fields.front(), scene.speed);
    si->setStateValidityChecker(st_checker);
    si->setMotionValidator(st_motion);
    ob::ScopedState<> start(space);
    start[0] = scene.start.x(), start[1] = scene.start.y(), start[2] = 0.0;
    ss.addStartState(start);
    st_goal =
        std::make_shared<SpaceTimeGoal>(si, scene.start, scene.goal, scene.goal_tolerance, seeds);
    ss.setGoal(st_goal);
  } else {
    checker = std::make_shared<FieldValidityChecker>(si, fields.front());
    motion = std::make_shared<SweptMotionValidator>(si, fields.front());
    si->setStateValidityChecker(checker);
    si->setMotionValidator(motion);
    ob::ScopedState<> start(space), goal(space);
    start[0] = scene.start.x(), start[1] = scene.start.y();
    goal[0] = scene.goal.x(), goal[1] = scene.goal.y();
    ss.setStartAndGoalStates(start, goal, scene.goal_tolerance);
  }
  ss.setup();

  ompl::tools::Benchmark bench(ss, scene.name);
  std::map<std::string, std::size_t> index;
  for (std::size_t m = 0; m < report.rows.size(); ++m) {
    ob::PlannerPtr planner = makePlanner(scene.planner, si);
    const std::string name = scene.planner + "_" + report.rows[m].method;
    planner->setName(name);
    index[name] = m;
    bench.addPlanner(planner);
  }
  std::size_t current = 0;
  int rep = 0;
  std::vector<double> lengths_sum(report.rows.size()), lengths_sq(report.rows.size()),
      time_sum(report.rows.size()), checks(report.rows.size()), motions(report.rows.size());
  bench.setPlannerSwitchEvent([&](const ob::PlannerPtr& p) {
    current = index.at(p->getName());
    rep = 0;
    if (report.moving) {
      st_checker->setField(st_fields[current]);
      st_motion->setField(st_fields[current]);
    } else {
      checker->setField(fields[current]);
      motion->setField(fields[current]);
    }
  });
  bench.setPreRunEvent([&](const ob::PlannerPtr& p) {
    seeds->reset(runSeed(opt.seed, rep++));
    if (auto* r = dynamic_cast<Reseedable*>(p.get()))
      r->reseed(seeds->next());
    if (st_goal)
      st_goal->reseed();
    if (report.moving) {
      st_checker->resetCalls();
      st_motion->resetCalls();
    } else {
      checker->resetCalls();
      motion->resetCalls();
    }
  });
  bench.setPostRunEvent([&](const ob::PlannerPtr&, ompl::tools::Benchmark::RunProperties& run) {
    MethodResult& row = report.rows[current];
    const double seconds = std::stod(run["time REAL"]);
    const double vc = report.moving ? st_checker->calls() : checker->calls();
    const double mc = report.moving ? st_motion->calls() : motion->calls();
    ++row.runs;
    time_sum[current] += 1000.0 * seconds;
    checks[current] += seconds > 0.0 ? vc / seconds : 0.0;
    motions[current] += seconds > 0.0 ? mc / seconds : 0.0;
    run["validity checks INTEGER"] = std::to_string(static_cast<std::uint64_t>(vc));
    run["motion checks INTEGER"] = std::to_string(static_cast<std::uint64_t>(mc));
    const ob::ProblemDefinitionPtr pdef = ss.getProblemDefinition();
    if (!pdef->hasExactSolution()) {
      say("plan: " + row.method + " run " + std::to_string(row.runs) + "/" + std::to_string(reps) +
          ": not solved");
      return;
    }
    og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
    shortcut(path, si);
    const std::vector<Waypoint> plan = waypoints(path, report.moving, scene.speed);
    const double len = planarLength(plan);
    ++row.solved;
    lengths_sum[current] += len;
    lengths_sq[current] += len * len;
    row.paths.push_back(plan);
    // Fly the plan against every episode's realisation.
    std::vector<FlightResult> results(static_cast<std::size_t>(episodes));
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        for (int e = t; e < episodes; e += threads)
          results[static_cast<std::size_t>(e)] =
              flyEpisode(plan, tracks[static_cast<std::size_t>(e)], flight);
      });
    }
    for (std::thread& th : pool)
      th.join();
    std::uint64_t losses = 0;
    for (const FlightResult& f : results) {
      losses += f.loss;
      row.min_distance = std::min(row.min_distance, f.min_distance);
      row.max_tracking_error = std::max(row.max_tracking_error, f.max_tracking_error);
    }
    row.flights += results.size();
    row.losses += losses;
    run["planar path length REAL"] = std::to_string(len);
    run["flights INTEGER"] = std::to_string(results.size());
    run["loss of separation flights INTEGER"] = std::to_string(losses);
    say("plan: " + row.method + " run " + std::to_string(row.runs) + "/" + std::to_string(reps) +
        ": length " + std::to_string(static_cast<long>(std::lround(len))) + " m, " +
        std::to_string(losses) + "/" + std::to_string(results.size()) + " flights lost separation");
  });
  ompl::tools::Benchmark::Request request(scene.plan_time, 4096.0, static_cast<unsigned>(reps),
                                          0.05, false, false, false);
  bench.benchmark(request);
  std::ostringstream log;
  bench.saveResultsToStream(log);
  report.ompl_log = log.str();

  for (std::size_t m = 0; m < report.rows.size(); ++m) {
    MethodResult& row = report.rows[m];
    const double n = row.solved;
    if (row.solved > 0) {
      row.path_length_mean = lengths_sum[m] / n;
      row.path_length_std =
          row.solved > 1
              ? std::sqrt(std::max(
                    0.0,
                    (lengths_sq[m] - n * row.path_length_mean * row.path_length_mean) / (n - 1.0)))
              : 0.0;
    }
    if (row.runs > 0) {
      row.plan_ms_mean = time_sum[m] / row.runs;
      row.checks_per_second = checks[m] / row.runs;
      row.motion_checks_per_second = motions[m] / row.runs;
    }
    if (row.flights == 0)
      row.min_distance = 0.0;
    row.los_rate = row.flights > 0 ? static_cast<double>(row.losses) / row.flights : 0.0;
    row.los_upper95 = wilsonUpper95(row.losses, row.flights);
  }
  return report;
}

}  // namespace obspace::planning
