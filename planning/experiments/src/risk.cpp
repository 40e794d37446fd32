#include <obspace/collision/collision.hpp>
#include <obspace/collision/spacetime.hpp>
#include <obspace/experiments/risk.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/jobs.hpp>
#include <obspace/obstacle_space/parallel.hpp>
#include <obspace/obstacle_space/version.hpp>
#include <obspace/scenarios/family.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>

namespace obspace::experiments {
namespace {

constexpr double kMinImprovement = 0.01;  // a round must cut the best arrival by 1% to go on

void validate(const TrackCertifyConfig& c, bool moves) {
  if (c.methods.empty())
    throw InvalidInput("certify-track: no method given");
  requireAlpha(c.base_alpha);
  if (c.calibration_instances < 19)
    throw InvalidInput("certify-track: at least 19 calibration instances (level 0.95)");
  if (c.samples < Samples::kMinCount)
    throw InvalidInput("certify-track: at least " + std::to_string(Samples::kMinCount) +
                       " samples");
  if (c.threads < 0)
    throw InvalidInput("certify-track: threads must be >= 0 (0: all cores)");
  const TrackSchedule& s = c.schedule;
  if (!moves) {
    if (s.slice != 0.0 || s.horizon != 0.0 || s.offset_lo != 0.0 || s.offset_hi != 0.0)
      throw InvalidInput("certify-track: " + c.family +
                         " obstacles do not move: a track certificate needs no schedule");
    return;
  }
  if (!(s.slice > 0.0) || !(s.horizon >= s.slice) || !std::isfinite(s.horizon) ||
      s.horizon / s.slice > 2000.0)
    throw InvalidInput(
        "certify-track: a moving family needs slice > 0 s and horizon >= slice "
        "(at most 2000 slices)");
  if (!(s.offset_lo >= 0.0) || !(s.offset_hi >= s.offset_lo) || !std::isfinite(s.offset_hi))
    throw InvalidInput("certify-track: offsets need 0 <= lo <= hi, finite");
}

// The track's sample times from 0 to the horizon, every trackStep(slice) [s] (scene time).
std::vector<double> trackGrid(const TrackSchedule& s) {
  const double step = trackStep(s.slice);
  std::vector<double> t;
  for (int j = 0; j * step <= s.horizon + 1e-9; ++j)
    t.push_back(j * step);
  return t;
}

double spent(const std::vector<double>& levels) {
  double r = 0.0;
  for (double a : levels)
    r += 1.0 - a;
  return r;
}

// The highest of `from` and the ladder's levels above it (within the certificate's top) at
// which the path clears the obstacle; nested tubes: the first level it does not clear ends it.
double highestCleared(const Scene& scene, const MovingObstacle& base, const TrackCertificate& cert,
                      const std::vector<double>& ladder, double from,
                      const std::vector<Waypoint>& path) {
  double level = from;
  for (double l : ladder) {
    if (!(l > level) || l > cert.maxLevel())
      continue;
    if (!pathClears(scene, atLevel(base, cert, l), path))
      break;
    level = l;
  }
  return level;
}

}  // namespace

namespace {

// The generators a scene builds for the family at the sample count (each must accept it).
std::vector<GeneratorPtr> trackGenerators(const TrackCertifyConfig& c) {
  SceneObstacle proto;
  proto.family = c.family;
  proto.visible = c.samples;
  std::vector<GeneratorPtr> out;
  for (const std::string& m : c.methods) {
    const auto given = c.options.find(m);
    out.push_back(sceneGenerator(c.runtime.registry(), m, proto,
                                 given == c.options.end() ? MethodOptions{} : given->second));
    const Generator& g = *out.back();
    if (c.samples < g.minSamples() || (g.maxSamples() > 0 && c.samples > g.maxSamples()))
      throw InvalidInput("certify-track: method " + m + " does not accept " +
                         std::to_string(c.samples) + " samples (" + g.identity().text() + ")");
  }
  return out;
}

// Calibration instance k: its offset, visible samples at every slice, one true track sampled on
// the grid, and each generator's score of that track against its tubes.
std::vector<double> instanceScores(const scenarios::Family& family, const TrackCertifyConfig& c,
                                   const std::vector<GeneratorPtr>& generators,
                                   const std::vector<double>& slices,
                                   const std::vector<double>& grid, int k) {
  using scenarios::streamSeed;
  const std::uint64_t s =
      streamSeed("certify/track-instance", c.seed, static_cast<std::uint64_t>(k));
  const scenarios::InstancePtr instance = family.instance(s);
  scenarios::Rng offset_rng(streamSeed("certify/track-offset", s, c.seed));
  const double offset =
      c.schedule.offset_lo + (c.schedule.offset_hi - c.schedule.offset_lo) *
                                 std::uniform_real_distribution<double>(0.0, 1.0)(offset_rng);
  std::vector<PointMatrix> visible;
  for (std::size_t l = 0; l < slices.size(); ++l) {
    scenarios::Rng rng(streamSeed("certify/track-visible", s, c.seed, l));
    visible.push_back(instance->sampleAt(offset + slices[l], c.samples, rng));
  }
  scenarios::Rng truth_rng(streamSeed("certify/track-truth", s, c.seed));
  std::vector<double> lead;
  for (double t : grid)
    lead.push_back(offset + t);
  std::vector<Point2> track;
  for (const PointMatrix& m : instance->realise(lead, 1, truth_rng))
    track.emplace_back(m.row(0).transpose());
  std::vector<double> scores;
  for (const GeneratorPtr& g : generators) {
    MovingObstacle mo;
    mo.times = slices;
    for (const PointMatrix& v : visible)
      mo.spaces.push_back(g->generateSpace(Samples(v), c.base_alpha));
    scores.push_back(trackScore(mo, grid, track));
  }
  return scores;
}

}  // namespace

std::vector<TrackCertificate> certifyTracks(
    const TrackCertifyConfig& c, const std::function<void(const std::string&)>& progress) {
  const scenarios::FamilyPtr family = scenarios::makeFamily(c.family);
  const bool moves = family->moving();
  validate(c, moves);
  const std::vector<GeneratorPtr> generators = trackGenerators(c);
  const std::vector<double> slices = moves ? c.schedule.sliceTimes() : std::vector<double>{0.0};
  const std::vector<double> grid = moves ? trackGrid(c.schedule) : std::vector<double>{0.0};
  JobTable table;  // job k: calibration instance k; every process gets every score
  table.name = "certify-track " + c.family;
  table.jobs = c.calibration_instances;
  table.everyone = true;
  table.unit = "calibration instances";
  const std::vector<std::vector<double>> records = runJobs<std::vector<double>>(
      table, c.runtime.workers(resolveThreads(c.threads)), Sharding{}, progress,
      [&](int k) { return instanceScores(*family, c, generators, slices, grid, k); });

  std::vector<TrackCertificate> out(c.methods.size());
  for (std::size_t m = 0; m < c.methods.size(); ++m) {
    TrackCertificate& t = out[m];
    t.identity = generators[m]->identity();
    t.family = c.family;
    t.samples = c.samples;
    t.base_alpha = c.base_alpha;
    t.family_moves = moves;
    if (moves)
      t.schedule = c.schedule;
    t.seed = c.seed;
    t.version = kVersion;
    for (const std::vector<double>& r : records)
      t.scores.push_back(r.at(m));
    std::sort(t.scores.begin(), t.scores.end());
    if (!std::isfinite(t.scores.back()))
      throw InvalidInput("certify-track: method " + c.methods[m] +
                         " gave a degenerate space (an infinite score)");
  }
  return out;
}

std::size_t applyTrackCertificate(Scene& scene, const TrackCertificate& cert) {
  const std::string method = cert.method();
  std::size_t applied = 0;
  SceneGenerators generators(scene.registry());
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    SceneObstacle& o = scene.obstacles[i];
    if (o.family != cert.family)
      continue;
    const std::string who = scene.path + ": obstacles[" + std::to_string(i) + "] (" + o.family +
                            ", method " + method + "): ";
    try {
      cert.requireFor(generators.at(method, o).identity(), o.visible, o.family);
    } catch (const InvalidInput& e) {
      throw InvalidInput(who + e.what());
    }
    const std::string mismatch = cert.scheduleMismatch(o.time_offset, scene.slice, scene.horizon);
    if (!mismatch.empty())
      throw InvalidInput(who + cert.where() + mismatch);
    o.track_certificates.insert_or_assign(method, cert);
    ++applied;
  }
  if (applied == 0)
    throw InvalidInput(cert.where() + "the scene has no " + cert.family + " obstacle");
  return applied;
}

std::vector<double> defaultRiskLadder() {
  return {0.9, 0.95, 0.98, 0.99, 0.995, 0.998, 0.999};
}

std::string allocationName(Allocation a) {
  return a == Allocation::uniform ? "uniform" : "allocated";
}

std::vector<double> uniformLevels(std::size_t n, double budget) {
  if (!(budget > 0.0 && budget < 1.0))
    throw InvalidInput("a risk budget must be in (0, 1)");
  return std::vector<double>(n, 1.0 - budget / static_cast<double>(std::max<std::size_t>(n, 1)));
}

MovingObstacle atLevel(const MovingObstacle& base, const TrackCertificate& cert, double level) {
  const double s = cert.scaleAt(level);
  MovingObstacle out;
  out.times = base.times;
  for (const ObstacleSpace& space : base.spaces)
    out.spaces.push_back(space.scaled(s));
  return out;
}

bool pathClears(const Scene& scene, const MovingObstacle& obstacle,
                const std::vector<Waypoint>& path) {
  if (scene.moving()) {
    const SpaceTimeField field({obstacle}, scene.separation, scene.speed, scene.horizon);
    for (std::size_t k = 1; k < path.size(); ++k) {
      if (!field.isSegmentFree(path[k - 1].p, path[k - 1].t, path[k].p, path[k].t))
        return false;
    }
    return true;
  }
  const ObstacleField field(std::vector<ObstacleSpace>{obstacle.spaces.front()}, scene.separation);
  for (std::size_t k = 1; k < path.size(); ++k) {
    if (!field.isSegmentFree(path[k - 1].p, path[k].p))
      return false;
  }
  return true;
}

namespace {

// One allocation under way: the obstacles' base spaces and certificates, the budget and ladder.
struct RiskSearch {
  const Scene& scene;
  const std::vector<MovingObstacle>& base;
  const std::vector<const TrackCertificate*>& certs;
  double budget;
  const std::vector<double>& ladder;
  std::uint64_t seed;
  const PlanFn& plan;

  std::vector<MovingObstacle> spacesAt(const std::vector<double>& levels) const {
    std::vector<MovingObstacle> s;
    for (std::size_t i = 0; i < base.size(); ++i)
      s.push_back(atLevel(base[i], *certs.at(i), levels[i]));
    return s;
  }
  std::optional<std::vector<Waypoint>> planAt(const std::vector<double>& levels, int round) const {
    return plan(spacesAt(levels),
                scenarios::streamSeed("plan/risk-round", seed, static_cast<std::uint64_t>(round)));
  }

  // Uniform levels leave no plan: plan at the ladder's lowest level and keep that plan if the
  // levels it clears (the highest for each obstacle) fit the budget.
  std::optional<std::vector<Waypoint>> relaxed(RiskAllocation& out, int round) const {
    std::optional<std::vector<Waypoint>> p =
        planAt(std::vector<double>(base.size(), ladder.front()), round);
    if (!p)
      return p;
    std::vector<double> cleared(base.size(), ladder.front());
    for (std::size_t i = 0; i < base.size(); ++i)
      cleared[i] = highestCleared(scene, base[i], *certs[i], ladder, 0.0, *p);
    if (spent(cleared) > budget + 1e-12)
      return std::nullopt;
    out.levels = cleared;
    return p;
  }

  // Raises each obstacle to the highest ladder level the best plan clears (nested: the first
  // level it does not clear ends the climb); those that stop below the ladder's top bind and
  // share the budget that frees, down to floor. False when nothing binds or nothing is freed.
  bool rebalance(RiskAllocation& out, const std::vector<Waypoint>& best, double floor) const {
    std::vector<std::size_t> binding;
    for (std::size_t i = 0; i < base.size(); ++i) {
      out.levels[i] = highestCleared(scene, base[i], *certs[i], ladder, out.levels[i], best);
      const double level = out.levels[i];
      if (std::any_of(ladder.begin(), ladder.end(),
                      [&](double l) { return l > level && l <= certs[i]->maxLevel(); }))
        binding.push_back(i);
    }
    const double freed = budget - spent(out.levels);
    if (binding.empty() || freed <= 1e-12)
      return false;
    for (std::size_t j : binding)
      out.levels[j] = std::max(floor, out.levels[j] - freed / static_cast<double>(binding.size()));
    return true;
  }
};

}  // namespace

RiskAllocation allocateRisk(const Scene& scene, const std::vector<MovingObstacle>& base,
                            const std::vector<const TrackCertificate*>& certs, double budget,
                            const std::vector<double>& ladder, int rounds, std::uint64_t seed,
                            const PlanFn& plan, double floor) {
  const RiskSearch alloc{scene, base, certs, budget, ladder, seed, plan};
  RiskAllocation out;
  out.levels = uniformLevels(base.size(), budget);
  std::optional<std::vector<Waypoint>> best;
  for (int r = 0; r < rounds; ++r) {
    const double before = best ? best->back().t : std::numeric_limits<double>::infinity();
    ++out.rounds;
    std::optional<std::vector<Waypoint>> p = alloc.planAt(out.levels, r);
    if (p && (!best || p->back().t < best->back().t))
      best = std::move(p);
    if (!best && r == 0 && rounds > 1) {
      ++out.rounds;
      ++r;
      best = alloc.relaxed(out, r);
    }
    if (!best)
      break;
    out.arrivals.push_back(best->back().t);
    if ((r > 0 && best->back().t > (1.0 - kMinImprovement) * before) || r + 1 == rounds)
      break;
    if (!alloc.rebalance(out, *best, floor))
      break;
  }
  out.spent = spent(out.levels);
  return out;
}

}  // namespace obspace::experiments
