#include <obspace/collision/spacetime.hpp>
#include <obspace/experiments/closed_loop.hpp>
#include <obspace/experiments/problem.hpp>
#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/limits.hpp>
#include <obspace/obstacle_space/parallel.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

namespace obspace::experiments {
namespace {

constexpr double kTimeEps = 1e-9;  // [s] two times this close are the same slice
// [m/s] The predictor's velocity kernel: the first tried, and the largest (about flat).
constexpr double kKernelMin = 0.25, kKernelMax = 64.0;

// The scene times a replan at time t plans over: t itself, then every slice after it.
std::vector<double> planTimes(const Scene& scene, double t) {
  std::vector<double> times{t};
  for (const double s : scene.sliceTimes()) {
    if (s > t + kTimeEps)
      times.push_back(s);
  }
  return times;
}

// The plan in force from time t on, in local time (t becomes 0), starting where it has the ego.
std::vector<Waypoint> remainder(const std::vector<Waypoint>& plan, double t) {
  std::vector<Waypoint> out{{planPosition(plan, t), 0.0}};
  for (const Waypoint& w : plan) {
    if (w.t > t + kTimeEps)
      out.push_back({w.p, w.t - t});
  }
  return out;
}

// The plan in force up to time t, then `next` (local time) from t on.
std::vector<Waypoint> splice(const std::vector<Waypoint>& plan, const std::vector<Waypoint>& next,
                             double t) {
  std::vector<Waypoint> out;
  for (const Waypoint& w : plan) {
    if (w.t < t - kTimeEps)
      out.push_back(w);
  }
  for (const Waypoint& w : next)
    out.push_back({w.p, w.t + t});
  return out;
}

// The scene seen from time t of the plan in force: the ego starts where the plan has it, heading
// along it, with the rest of the horizon and the replan budget.
Scene localScene(const Scene& scene, const std::vector<Waypoint>& plan, double t) {
  Scene local = scene;
  local.start = planPosition(plan, t);
  const Point2 ahead = planPosition(plan, t + scene.control_step) - local.start;
  if (ahead.norm() > 0.0)
    local.start_heading = std::atan2(ahead.y(), ahead.x());
  local.horizon = scene.horizon - t;
  local.plan_iterations = scene.replan.iterations;
  if (!scene.fixedWing()) {
    // A holonomic ego goes on at its velocity for one observation period (the commitment) and
    // leaves from there, its first corner blended like the others (flyable).
    const double commit = 1.0 / scene.sensor->rate;
    const Point2 velocity = ahead / scene.control_step;
    local.approach = local.start;
    local.start = local.start + commit * velocity;
    local.start_time = commit;
  }
  return local;
}

}  // namespace

TrackPool::TrackPool(const PlacedObstacle& o, int particles, double dt, double end,
                     std::uint64_t seed) {
  if (particles < 1 || !(dt > 0.0) || !(end >= 0.0))
    throw InvalidInput("track pool: particles >= 1, dt > 0 and end >= 0 needed");
  scenarios::Rng rng(seed);
  flights_ = realiseTracks(o, particles, dt, end, rng);
}

double TrackPool::bytes(int particles, double dt, double end, bool moving) {
  const double steps = moving ? std::floor(end / dt) + 1.0 : 1.0;
  return 16.0 * particles * steps;
}

namespace {

// The offset model of one prediction (docs/planning.md, "Closed loop"): observation j (time t_j,
// s_j = t_j - t_last) of a flight x_k is z_j = x_k(t_j) + b + d s_j + noise, per axis, with b
// flat and d ~ N(0, kernel^2). The design is the same for every flight, so the posterior
// precision `a` of (b, d) is too; per flight, the posterior mean of (b, d) per axis and the log of
// its marginal likelihood up to a shared constant.
struct OffsetFit {
  Eigen::Matrix2d a;                  // posterior precision of (b, d), per axis
  std::vector<Eigen::Matrix2d> mean;  // per flight: columns x and y, rows b and d
  std::vector<double> log_weight;     // per flight
  double effective_size = 0.0;
};

OffsetFit fitOffsets(const TrackPool& pool, const std::vector<Observation>& obs, std::size_t first,
                     double noise, double kernel) {
  const double last = obs.back().t, inv = 1.0 / (noise * noise);
  OffsetFit fit;
  fit.a.setZero();
  for (std::size_t j = first; j < obs.size(); ++j) {
    const double sj = obs[j].t - last;
    fit.a += inv * (Eigen::Matrix2d() << 1.0, sj, sj, sj * sj).finished();
  }
  fit.a(1, 1) += 1.0 / (kernel * kernel);
  const Eigen::Matrix2d cov = fit.a.inverse();
  fit.mean.resize(pool.size());
  fit.log_weight.resize(pool.size());
  for (std::size_t k = 0; k < pool.size(); ++k) {
    Eigen::Matrix2d xr = Eigen::Matrix2d::Zero();  // X' r per axis, times 1 / noise^2
    double rr = 0.0;
    for (std::size_t j = first; j < obs.size(); ++j) {
      const Point2 r = obs[j].z - pool.at(k, obs[j].t);
      const double sj = obs[j].t - last;
      xr.col(0) += inv * Eigen::Vector2d(r.x(), sj * r.x());
      xr.col(1) += inv * Eigen::Vector2d(r.y(), sj * r.y());
      rr += inv * r.squaredNorm();
    }
    fit.mean[k] = cov * xr;
    fit.log_weight[k] = -0.5 * (rr - (fit.mean[k].cwiseProduct(xr)).sum());
  }
  const double top = *std::max_element(fit.log_weight.begin(), fit.log_weight.end());
  double sum = 0.0, sum_sq = 0.0;
  for (const double lw : fit.log_weight) {
    const double w = std::exp(lw - top);
    sum += w, sum_sq += w * w;
  }
  fit.effective_size = sum * sum / sum_sq;
  return fit;
}

}  // namespace

Prediction predictObstacle(const TrackPool& pool, const std::vector<Observation>& observations,
                           const std::vector<double>& times, Eigen::Index n, double noise,
                           double window, scenarios::Rng& rng) {
  if (n < 1 || !(noise > 0.0) || !(window > 0.0))
    throw InvalidInput("prediction: n >= 1, noise > 0 and window > 0 needed");
  Prediction out;
  out.samples.assign(times.size(), PointMatrix(n, 2));
  if (observations.empty()) {  // the prior: flights drawn uniformly
    std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
    out.effective_size = static_cast<double>(pool.size());
    for (Eigen::Index r = 0; r < n; ++r) {
      const std::size_t k = pick(rng);
      for (std::size_t i = 0; i < times.size(); ++i)
        out.samples[i].row(r) = pool.at(k, times[i]).transpose();
    }
    return out;
  }
  std::size_t first = observations.size();  // the window: observations[first..]
  while (first > 0 && observations[first - 1].t >= observations.back().t - window)
    --first;
  // The smallest velocity kernel (from kKernelMin, doubling) that keeps n flights' worth of
  // weight, or as many as the pool can give.
  const double target = std::min(static_cast<double>(n), 0.5 * static_cast<double>(pool.size()));
  double kernel = kKernelMin;
  OffsetFit fit = fitOffsets(pool, observations, first, noise, kernel);
  while (fit.effective_size < target && kernel < kKernelMax) {
    kernel *= 2.0;
    fit = fitOffsets(pool, observations, first, noise, kernel);
  }
  out.effective_size = fit.effective_size;
  out.kernel = kernel;
  const double top = *std::max_element(fit.log_weight.begin(), fit.log_weight.end());
  std::vector<double> weight(pool.size());
  for (std::size_t k = 0; k < pool.size(); ++k)
    weight[k] = std::exp(fit.log_weight[k] - top);
  std::discrete_distribution<std::size_t> pick(weight.begin(), weight.end());
  const Eigen::Matrix2d chol = Eigen::Matrix2d(fit.a.inverse()).llt().matrixL();
  std::normal_distribution<double> unit(0.0, 1.0);
  const double last = observations.back().t;
  for (Eigen::Index r = 0; r < n; ++r) {
    const std::size_t k = pick(rng);
    Eigen::Matrix2d bd = fit.mean[k];  // rows b, d; columns x, y
    for (int axis = 0; axis < 2; ++axis) {
      const double u0 = unit(rng);
      bd.col(axis) += chol * Eigen::Vector2d(u0, unit(rng));
    }
    for (std::size_t i = 0; i < times.size(); ++i) {
      const double lead = times[i] - last;
      const Point2 offset(bd(0, 0) + bd(1, 0) * lead, bd(0, 1) + bd(1, 1) * lead);
      out.samples[i].row(r) = (pool.at(k, times[i]) + offset).transpose();
    }
  }
  return out;
}

MovingObstacle cutAt(const MovingObstacle& o, double t) {
  if (o.spaces.size() <= 1)
    return o;
  MovingObstacle out;
  out.spaces.push_back(crossSectionAt(o, std::clamp(t, o.times.front(), o.times.back())));
  out.times.push_back(0.0);
  for (std::size_t j = 0; j < o.times.size(); ++j) {
    if (o.times[j] > t + kTimeEps) {
      out.times.push_back(o.times[j] - t);
      out.spaces.push_back(o.spaces[j]);
    }
  }
  if (out.times.size() == 1) {  // past the last slice: it holds from now on
    out.times.push_back(1.0);
    out.spaces.push_back(out.spaces.front());
  }
  return out;
}

std::vector<TrackPool> makeTrackPools(const Scene& scene,
                                      const std::vector<PlacedObstacle>& obstacles,
                                      std::uint64_t seed) {
  const auto [dt, end] = trackSpan(scene);
  double bytes = 0.0;
  for (const PlacedObstacle& o : obstacles)
    bytes += 2.0 * TrackPool::bytes(scene.replan.particles, dt, end, o.instance->moving());
  requireMemory(bytes, scene.path + ": the closed loop's pools of simulated flights");
  std::vector<TrackPool> pools;
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    pools.emplace_back(obstacles[i], scene.replan.particles, dt, end,
                       scenarios::streamSeed("closed/pool", seed, i));
  return pools;
}

namespace {

// One closed-loop flight's state between the flight's ticks.
class ClosedLoop {
 public:
  ClosedLoop(const ClosedLoopContext& c, const std::vector<Waypoint>& plan,
             const std::vector<ObstacleTrack>& truth, std::uint64_t seed, ClosedLoopFlight& out,
             std::vector<ClosedLoopTick>* record)
      : record_(record),
        c_(c),
        scene_(*c.scene),
        truth_(truth),
        seed_(seed),
        out_(out),
        in_force_(plan),
        seen_(truth.size()),
        noise_rng_(scenarios::streamSeed("closed/observe", seed)),
        noise_(0.0, scene_.sensor->noise),
        next_replan_(scene_.replan.period) {}

  /// The plan in force now.
  const std::vector<Waypoint>& inForce() const { return in_force_; }

  std::optional<std::vector<Waypoint>> tick(double t, const Point2& ego, const Point2& velocity,
                                            const std::vector<Point2>& truth) {
    ego_ = ego, ego_velocity_ = velocity;
    if (record_)
      record_->push_back({t, {}, {}, {}});
    observe(t, ego, truth);
    ++ticks_;
    if (t >= in_force_.back().t - kTimeEps || scene_.horizon - t < scene_.slice)
      return std::nullopt;  // the plan is flown out, or too little horizon is left to plan in
    const auto began = std::chrono::steady_clock::now();
    const std::vector<MovingObstacle> spaces = spacesAt(t);
    if (record_)
      record_->back().spaces = spaces;
    const Scene local = localScene(scene_, in_force_, t);
    const std::unique_ptr<PlanningProblem> problem = makePlanningProblem(local, {spaces});
    problem->useField(0);
    const std::vector<Waypoint> rest = remainder(in_force_, t);
    const bool valid = problem->pathFree(rest, 0.0);
    const bool due = t >= next_replan_ - kTimeEps;
    if (valid && !due)
      return std::nullopt;
    if (!due)
      ++out_.triggered;
    next_replan_ = t + scene_.replan.period;
    const std::optional<std::vector<Waypoint>> next = planOn(
        *problem, local,
        scenarios::streamSeed("closed/planner", seed_, static_cast<std::uint64_t>(out_.replans)));
    ++out_.replans;
    out_.latency_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began)
            .count());
    if (next && speedStepFlyable(*next, t) &&
        (!valid || next->back().t < rest.back().t - kTimeEps)) {
      in_force_ = splice(in_force_, *next, t);
      ++out_.adopted;
      if (record_)
        record_->back().adopted = in_force_;
      return in_force_;
    }
    if (!valid)
      ++out_.stuck;
    return std::nullopt;
  }

 private:
  void observe(double t, const Point2& ego, const std::vector<Point2>& truth) {
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if ((truth[i] - ego).norm() > scene_.sensor->range)
        continue;
      const double dx = noise_(noise_rng_);
      seen_[i].push_back({t, truth[i] + Point2(dx, noise_(noise_rng_))});
      if (record_)
        record_->back().observations.emplace_back(i, seen_[i].back().z);
    }
  }

  // Every obstacle over [t, horizon] in local time: an observed one from its prediction, the
  // others as the open loop has them.
  std::vector<MovingObstacle> spacesAt(double t) {
    const std::vector<double> times = planTimes(scene_, t);
    std::vector<MovingObstacle> out;
    for (std::size_t i = 0; i < seen_.size(); ++i) {
      const MovingObstacle& open = (*c_.open_spaces)[i];
      if (seen_[i].empty()) {
        out.push_back(cutAt(open, t));
        continue;
      }
      const TrackPool& pool = (*c_.pools)[i];
      const std::vector<double> at = pool.moving() ? times : std::vector<double>{t};
      scenarios::Rng rng(scenarios::streamSeed("closed/predict", seed_, ticks_, i));
      const Prediction p = predictObstacle(pool, seen_[i], at, scene_.obstacles[i].visible,
                                           scene_.sensor->noise, scene_.replan.window, rng);
      MovingObstacle mo;
      try {
        for (std::size_t k = 0; k < at.size(); ++k) {
          mo.spaces.push_back(
              c_.generators->at(c_.method, i).generateSpace(Samples(p.samples[k]), scene_.alpha));
          mo.times.push_back(at[k] - t);
        }
      } catch (const ModelMismatch&) {
        ++out_.refused;  // the model does not fit this prediction: the open loop's spaces
        out.push_back(cutAt(open, t));
        continue;
      }
      for (std::size_t k = 0; k < at.size(); ++k) {
        ++out_.checked;
        out_.covered += mo.spaces[k].contains(truth_[i].at(at[k])) ? 1 : 0;
      }
      if (mo.spaces.size() == 1 && pool.moving()) {  // at the horizon: hold
        mo.spaces.push_back(mo.spaces.front());
        mo.times.push_back(1.0);
      }
      out.push_back(std::move(mo));
    }
    return out;
  }

  std::vector<ClosedLoopTick>* record_;
  Point2 ego_{0.0, 0.0}, ego_velocity_{0.0, 0.0};  // at the tick
  const ClosedLoopContext& c_;
  const Scene& scene_;
  // A fixed-wing ego changes speed at its acceleration limit: a new plan whose first motion's
  // speed differs from the ego's by dv puts it about dv^2 / (2 acceleration) behind or ahead of
  // its reference, on top of the distance it has from it now. Kept within half the tracking
  // limit. (A holonomic replan's corner blends already hold its velocity changes to the limit.)
  bool speedStepFlyable(const std::vector<Waypoint>& next, double t) const {
    if (!scene_.fixedWing() || next.size() < 2)
      return true;
    const double planned =
        (next[1].p - next[0].p).norm() / std::max(next[1].t - next[0].t, kTimeEps);
    const double dv = planned - ego_velocity_.norm();
    const double off = (ego_ - planPosition(in_force_, t)).norm();
    return off + dv * dv / (2.0 * scene_.acceleration) <= 0.5 * kTrackingLimit * scene_.separation;
  }

  const std::vector<ObstacleTrack>& truth_;
  std::uint64_t seed_;
  ClosedLoopFlight& out_;
  std::vector<Waypoint> in_force_;
  std::vector<std::vector<Observation>> seen_;
  scenarios::Rng noise_rng_;
  std::normal_distribution<double> noise_;
  double next_replan_;
  std::uint64_t ticks_ = 0;
};

}  // namespace

ClosedLoopFlight flyClosedLoop(const ClosedLoopContext& c, const std::vector<Waypoint>& plan,
                               const std::vector<ObstacleTrack>& truth, std::uint64_t seed,
                               std::vector<ClosedLoopTick>* record, std::vector<Waypoint>* track,
                               std::vector<Waypoint>* final_plan) {
  if (c.scene == nullptr || !c.scene->closedLoop() || c.generators == nullptr ||
      c.open_spaces == nullptr || c.pools == nullptr || c.open_spaces->size() != truth.size() ||
      c.pools->size() != truth.size())
    throw InvalidInput(
        "closed loop: a closed-loop scene, its generators, open-loop spaces and "
        "pools for every obstacle are needed");
  ClosedLoopFlight out;
  ClosedLoop loop(c, plan, truth, seed, out, record);
  FlightHook hook;
  hook.period = 1.0 / c.scene->sensor->rate;
  hook.tick = [&loop](double t, const Point2& ego, const Point2& velocity,
                      const std::vector<Point2>& positions) {
    return loop.tick(t, ego, velocity, positions);
  };
  out.flight = flyEpisode(plan, truth, flightConfig(*c.scene), track, &hook);
  if (final_plan)
    *final_plan = loop.inForce();
  return out;
}

ClosedLoopSummary flyClosedLoops(const ClosedLoopContext& c, const std::vector<Waypoint>& plan,
                                 const std::vector<std::vector<ObstacleTrack>>& episodes,
                                 std::uint64_t seed, const Workers& workers) {
  std::vector<ClosedLoopFlight> flights(episodes.size());
  parallelFor(static_cast<int>(episodes.size()), workers, [&](int e) {
    const auto k = static_cast<std::size_t>(e);
    flights[k] =
        flyClosedLoop(c, plan, episodes[k], scenarios::streamSeed("closed/flight", seed, k));
  });
  ClosedLoopSummary s;
  for (const ClosedLoopFlight& f : flights) {
    ++s.flights;
    s.losses += f.flight.loss ? 1 : 0;
    s.reached += f.flight.reached ? 1 : 0;
    s.min_distance = std::min(s.min_distance, f.flight.min_distance);
    s.max_tracking_error = std::max(s.max_tracking_error, f.flight.max_tracking_error);
    s.untracked += f.flight.max_tracking_error > kTrackingLimit * c.scene->separation ? 1 : 0;
    s.arrival_sum += f.flight.duration;
    s.arrival_sq += f.flight.duration * f.flight.duration;
    s.length_sum += f.flight.length;
    s.replans += static_cast<std::uint64_t>(f.replans);
    s.adopted += static_cast<std::uint64_t>(f.adopted);
    s.triggered += static_cast<std::uint64_t>(f.triggered);
    s.stuck += static_cast<std::uint64_t>(f.stuck);
    s.refused += static_cast<std::uint64_t>(f.refused);
    s.checked += f.checked;
    s.covered += f.covered;
    s.latency_ms.insert(s.latency_ms.end(), f.latency_ms.begin(), f.latency_ms.end());
  }
  return s;
}

}  // namespace obspace::experiments
