#include <obspace/collision/collision.hpp>
#include <obspace/collision/spacetime.hpp>
#include <obspace/experiments/problem.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <obspace/collision/dubins.hpp>
#include <obspace/collision/strrtstar.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>

namespace obspace::experiments {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// RealVectorStateSampler whose generator is seeded from the run's seed sequence.
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

// What planar and space-time problems share: one field per method behind one checker and one
// motion validator, and the seed sequence of the samplers.
template <typename Field, typename Checker, typename Validator>
class FieldProblem : public PlanningProblem {
 public:
  og::SimpleSetup& setup() override { return *setup_; }
  std::size_t fieldCount() const override { return fields_.size(); }
  void useField(std::size_t m) override {
    checker_->setField(fields_.at(m));
    validator_->setField(fields_.at(m));
  }
  std::uint32_t beginRun(std::uint64_t seed) override {
    seeds_->reset(seed);
    const std::uint32_t planner_seed = seeds_->next();
    restartGoal();
    checker_->resetCalls();
    validator_->resetCalls();
    return planner_seed;
  }
  std::uint64_t stateChecks() const override { return checker_->calls(); }
  std::uint64_t motionChecks() const override { return validator_->calls(); }
  std::string blockedEndpoint() const override {
    if (!startFree())
      return "the start lies within the separation radius of this method's obstacle space";
    if (!goalFree())
      return "the goal lies within the separation radius of this method's obstacle space";
    return "";
  }

 protected:
  virtual void restartGoal() {}
  virtual bool startFree() const = 0;
  virtual bool goalFree() const = 0;
  // Builds the setup over the space, with field 0 in the checker and validator.
  template <typename... ValidatorArgs>
  void build(const ob::StateSpacePtr& space, const ValidatorArgs&... args) {
    setup_ = std::make_unique<og::SimpleSetup>(space);
    const ob::SpaceInformationPtr si = setup_->getSpaceInformation();
    checker_ = std::make_shared<Checker>(si, fields_.front());
    validator_ = std::make_shared<Validator>(si, fields_.front(), args...);
    si->setStateValidityChecker(checker_);
    si->setMotionValidator(validator_);
  }

  std::shared_ptr<SeedSequence> seeds_ = std::make_shared<SeedSequence>();
  std::vector<std::shared_ptr<const Field>> fields_;
  std::unique_ptr<og::SimpleSetup> setup_;
  std::shared_ptr<Checker> checker_;
  std::shared_ptr<Validator> validator_;
};

// A planar Dubins sampler (x, y uniform in the bounds, heading uniform) with its own seed.
class SeededDubinsSampler final : public ob::StateSampler {
 public:
  SeededDubinsSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::StateSampler(space) {
    rng_.setLocalSeed(seed);
  }
  void sampleUniform(ob::State* state) override {
    const auto& b = space_->as<ob::SE2StateSpace>()->getBounds();
    auto* s = state->as<ob::SE2StateSpace::StateType>();
    s->setXY(rng_.uniformReal(b.low[0], b.high[0]), rng_.uniformReal(b.low[1], b.high[1]));
    s->setYaw(rng_.uniformReal(-kPi, kPi));
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double d) override {
    const auto* c = near->as<ob::SE2StateSpace::StateType>();
    auto* s = state->as<ob::SE2StateSpace::StateType>();
    s->setXY(rng_.uniformReal(c->getX() - d, c->getX() + d),
             rng_.uniformReal(c->getY() - d, c->getY() + d));
    s->setYaw(rng_.uniformReal(-kPi, kPi));
    space_->enforceBounds(state);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double sd) override {
    const auto* c = mean->as<ob::SE2StateSpace::StateType>();
    auto* s = state->as<ob::SE2StateSpace::StateType>();
    s->setXY(rng_.gaussian(c->getX(), sd), rng_.gaussian(c->getY(), sd));
    s->setYaw(rng_.uniformReal(-kPi, kPi));
    space_->enforceBounds(state);
  }

 private:
  static constexpr double kPi = std::numbers::pi;
};

// Timed waypoints along each motion of the path as the space interpolates it, a point at most
// every `step` metres of planar length; time from time_of (space-time) or at constant speed.
std::vector<Waypoint> densify(const og::PathGeometric& path, const PlaneView& view, double step,
                              const std::function<double(const ob::State*)>& time_of,
                              double speed) {
  const ob::SpaceInformationPtr& si = path.getSpaceInformation();
  std::vector<Waypoint> out;
  ob::State* mid = si->allocState();
  double t = 0.0;
  for (std::size_t k = 0; k < path.getStateCount(); ++k) {
    const ob::State* b = path.getState(k);
    if (k == 0) {
      out.push_back({view.xy(b), time_of ? time_of(b) : 0.0});
      continue;
    }
    const ob::State* a = path.getState(k - 1);
    const double length = view.length(a, b);
    const int n = view.straight() ? 1 : std::max(1, static_cast<int>(std::ceil(length / step)));
    const double ta = time_of ? time_of(a) : t, tb = time_of ? time_of(b) : t + length / speed;
    for (int i = 1; i <= n; ++i) {
      const double f = static_cast<double>(i) / n;
      si->getStateSpace()->interpolate(a, b, f, mid);
      out.push_back({view.xy(mid), ta + f * (tb - ta)});
    }
    t = tb;
  }
  si->freeState(mid);
  return out;
}

// Waypoint spacing along Dubins motions: this share of the planned turn radius (a chord of it
// strays 0.0003 rho from its arc).
constexpr double kWaypointShare = 0.05;

class PlanarProblem final
    : public FieldProblem<ObstacleField, FieldValidityChecker, SweptMotionValidator> {
 public:
  PlanarProblem(const Scene& scene, const std::vector<std::vector<MovingObstacle>>& spaces)
      : speed_(scene.speed),
        accel_(scene.fixedWing() ? 0.0 : kProfileAccelShare * scene.acceleration),
        step_(scene.control_step),
        spacing_(kWaypointShare * scene.planTurnRadius()) {
    for (const std::vector<MovingObstacle>& method : spaces) {
      std::vector<ObstacleSpace> polygons;
      for (const MovingObstacle& mo : method)
        polygons.push_back(mo.spaces.front());
      fields_.push_back(std::make_shared<ObstacleField>(polygons, scene.separation));
    }
    ob::RealVectorBounds b(2);
    b.setLow(0, scene.x0), b.setHigh(0, scene.x1);
    b.setLow(1, scene.y0), b.setHigh(1, scene.y1);
    std::shared_ptr<SeedSequence> seeds = seeds_;
    ob::StateSpacePtr space;
    if (scene.fixedWing()) {
      auto dubins = std::make_shared<DubinsSpace>(scene.planTurnRadius());
      dubins->setBounds(b);
      dubins->setStateSamplerAllocator([seeds](const ob::StateSpace* s) {
        return std::make_shared<SeededDubinsSampler>(s, seeds->next());
      });
      space = dubins;
    } else {
      auto plane = std::make_shared<ob::RealVectorStateSpace>(2);
      plane->setBounds(b);
      plane->setStateSamplerAllocator([seeds](const ob::StateSpace* s) {
        return std::make_shared<SeededSampler>(s, seeds->next());
      });
      space = plane;
    }
    build(space);
    view_ = std::make_unique<PlaneView>(*space);
    ob::ScopedState<> start(space), goal(space);
    if (scene.fixedWing()) {
      auto* s = start->as<ob::SE2StateSpace::StateType>();
      s->setXY(scene.start.x(), scene.start.y()), s->setYaw(scene.start_heading);
      goal_ = std::make_shared<PlanarGoal>(setup_->getSpaceInformation(), scene.goal,
                                           scene.goal_tolerance, seeds_);
      setup_->setStartState(start);
      setup_->setGoal(goal_);
    } else {
      start[0] = scene.start.x(), start[1] = scene.start.y();
      goal[0] = scene.goal.x(), goal[1] = scene.goal.y();
      setup_->setStartAndGoalStates(start, goal, scene.goal_tolerance);
    }
    setup_->setup();
    start_ = scene.start;
    goal_point_ = scene.goal;
  }
  std::vector<Waypoint> waypoints(const og::PathGeometric& path) const override {
    std::vector<Waypoint> timed = densify(path, *view_, spacing_, {}, speed_);
    if (accel_ == 0.0)
      return timed;  // fixed-wing: Dubins curves at top speed
    std::vector<Point2> xy;
    for (const Waypoint& w : timed)
      xy.push_back(w.p);
    return timeRestToRest(xy, speed_, accel_, step_);  // holonomic: stop at corners
  }
  bool spaceTime() const override { return false; }
  bool pathFree(const std::vector<Waypoint>& path, double margin) const override {
    for (std::size_t k = 1; k < path.size(); ++k) {
      if (!checker_->field().isSegmentFree(path[k - 1].p, path[k].p, margin))
        return false;
    }
    return true;
  }
  std::optional<SpaceTimeContext> spaceTimeContext() const override { return std::nullopt; }

 protected:
  void restartGoal() override {
    if (goal_)
      goal_->reseed();
  }
  bool startFree() const override { return checker_->field().isFree(start_); }
  bool goalFree() const override { return checker_->field().isFree(goal_point_); }

 private:
  // Reach the goal position within the tolerance with any heading (fixed-wing); goal states at
  // the goal position with a uniform heading.
  class PlanarGoal final : public ob::GoalSampleableRegion {
   public:
    PlanarGoal(const ob::SpaceInformationPtr& si, const Point2& goal, double tolerance,
               std::shared_ptr<SeedSequence> seeds)
        : ob::GoalSampleableRegion(si), goal_(goal), seeds_(std::move(seeds)) {
      setThreshold(tolerance);
      reseed();
    }
    double distanceGoal(const ob::State* s) const override {
      const auto* v = s->as<ob::SE2StateSpace::StateType>();
      return (Point2(v->getX(), v->getY()) - goal_).norm();
    }
    void sampleGoal(ob::State* s) const override {
      auto* v = s->as<ob::SE2StateSpace::StateType>();
      v->setXY(goal_.x(), goal_.y());
      v->setYaw(rng_.uniformReal(-std::numbers::pi, std::numbers::pi));
    }
    unsigned int maxSampleCount() const override { return std::numeric_limits<unsigned>::max(); }
    void reseed() { rng_.setLocalSeed(seeds_->next()); }

   private:
    Point2 goal_;
    std::shared_ptr<SeedSequence> seeds_;
    mutable ompl::RNG rng_;
  };

  double speed_, accel_, step_, spacing_;
  Point2 start_{0.0, 0.0}, goal_point_{0.0, 0.0};
  std::unique_ptr<PlaneView> view_;
  std::shared_ptr<PlanarGoal> goal_;
};

class SpaceTimeProblem final
    : public FieldProblem<SpaceTimeField, SpaceTimeValidityChecker, SpaceTimeMotionValidator> {
 public:
  SpaceTimeProblem(const Scene& scene, const std::vector<std::vector<MovingObstacle>>& spaces)
      : speeds_{scene.fixedWing() ? scene.min_speed : 0.0, scene.speed},
        spacing_(kWaypointShare * scene.planTurnRadius()) {
    for (const std::vector<MovingObstacle>& method : spaces) {
      fields_.push_back(
          std::make_shared<SpaceTimeField>(method, scene.separation, scene.speed, scene.horizon));
    }
    std::shared_ptr<ob::StateSpace> space;
    SpaceTimeExtent extent;
    if (scene.fixedWing()) {
      auto st =
          std::make_shared<DubinsSpaceTime>(scene.x0, scene.x1, scene.y0, scene.y1, scene.horizon,
                                            scene.planTurnRadius(), scene.speed);
      extent = st->extent();
      space = st;
    } else {
      auto st = std::make_shared<SpaceTimeStateSpace>(scene.x0, scene.x1, scene.y0, scene.y1,
                                                      scene.horizon, scene.speed);
      extent = st->extent();
      space = st;
    }
    std::shared_ptr<SeedSequence> seeds = seeds_;
    const Point2 start = scene.start, goal = scene.goal;
    space->setStateSamplerAllocator([seeds, extent, start, goal](const ob::StateSpace* s) {
      return std::make_shared<SpaceTimeSampler>(s, extent, start, goal, seeds->next());
    });
    view_ = std::make_unique<SpaceTimeView>(*space);
    build(space, speeds_, *view_);
    if (!scene.fixedWing()) {
      // What the holonomic ego flies at each corner (runner.cpp's flyable), checked on the field
      // in use.
      const double accel = kProfileAccelShare * scene.acceleration;
      corners_.emplace(
          accel, chordStray(accel, scene.control_step),
          [this](const Point2& a, double ta, const Point2& b, double tb, double margin) {
            return checker_->field().isSegmentFree(a, ta, b, tb, margin);
          });
    }
    ob::ScopedState<> s0(space);
    view_->place(s0.get(), scene.start, scene.start_heading, scene.start_time);
    if (scene.approach)
      approach_.emplace(*scene.approach, 0.0);
    setup_->addStartState(s0);
    goal_ = std::make_shared<SpaceTimeGoal>(setup_->getSpaceInformation(), extent, scene.start,
                                            scene.goal, scene.goal_tolerance, seeds_);
    setup_->setGoal(goal_);
    setup_->setOptimizationObjective(
        std::make_shared<ArrivalTimeObjective>(setup_->getSpaceInformation(), *view_));
    setup_->setup();
    start_ = scene.start;
    start_time_ = scene.start_time;
    goal_point_ = scene.goal;
    times_ = scene.sliceTimes();
  }
  std::vector<Waypoint> waypoints(const og::PathGeometric& path) const override {
    const SpaceTimeView& view = *view_;
    return densify(
        path, view.plane(), spacing_, [&view](const ob::State* s) { return view.time(s); }, 0.0);
  }
  bool spaceTime() const override { return true; }
  bool pathFree(const std::vector<Waypoint>& path, double margin) const override {
    const SpaceTimeField& field = checker_->field();
    for (std::size_t k = 1; k < path.size(); ++k) {
      const Waypoint &a = path[k - 1], &b = path[k];
      if (!(b.t > a.t) || (b.p - a.p).norm() > speeds_.max * (b.t - a.t) * (1.0 + 1e-9) ||
          b.t > field.horizon() || !field.isSegmentFree(a.p, a.t, b.p, b.t, margin))
        return false;
    }
    return true;
  }
  std::optional<SpaceTimeContext> spaceTimeContext() const override {
    return SpaceTimeContext{*view_, speeds_, corners_, approach_};
  }

 protected:
  void restartGoal() override { goal_->reseed(); }
  bool startFree() const override { return checker_->field().isFree(start_, start_time_); }
  bool goalFree() const override {
    for (double t : times_) {
      if (checker_->field().isFree(goal_point_, t))
        return true;
    }
    return false;
  }

 private:
  Point2 start_{0.0, 0.0}, goal_point_{0.0, 0.0};
  double start_time_ = 0.0;
  std::vector<double> times_;
  SpeedBounds speeds_;
  double spacing_;
  std::optional<CornerRule> corners_;
  std::optional<std::pair<Point2, double>> approach_;
  std::unique_ptr<SpaceTimeView> view_;
  std::shared_ptr<SpaceTimeGoal> goal_;
};

}  // namespace

std::unique_ptr<PlanningProblem> makePlanningProblem(
    const Scene& scene, const std::vector<std::vector<MovingObstacle>>& spaces) {
  if (spaces.empty())
    throw InvalidInput("plan: no obstacle spaces to plan with");
  if (scene.moving())
    return std::make_unique<SpaceTimeProblem>(scene, spaces);
  return std::make_unique<PlanarProblem>(scene, spaces);
}

}  // namespace obspace::experiments
