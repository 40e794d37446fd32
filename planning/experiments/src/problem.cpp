#include <obspace/collision/collision.hpp>
#include <obspace/collision/spacetime.hpp>
#include <obspace/experiments/problem.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>

namespace obspace::planning {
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

 protected:
  virtual void restartGoal() {}
  // Builds the setup over the space, with field 0 in the checker and validator.
  template <typename... ValidatorArgs>
  void build(const ob::StateSpacePtr& space, ValidatorArgs... args) {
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

class PlanarProblem final
    : public FieldProblem<ObstacleField, FieldValidityChecker, SweptMotionValidator> {
 public:
  PlanarProblem(const Scene& scene, const std::vector<std::vector<MovingObstacle>>& spaces)
      : speed_(scene.speed) {
    for (const std::vector<MovingObstacle>& method : spaces) {
      std::vector<ObstacleSpace> polygons;
      for (const MovingObstacle& mo : method)
        polygons.push_back(mo.spaces.front());
      fields_.push_back(std::make_shared<ObstacleField>(polygons, scene.separation));
    }
    auto space = std::make_shared<ob::RealVectorStateSpace>(2);
    ob::RealVectorBounds b(2);
    b.setLow(0, scene.x0), b.setHigh(0, scene.x1);
    b.setLow(1, scene.y0), b.setHigh(1, scene.y1);
    space->setBounds(b);
    std::shared_ptr<SeedSequence> seeds = seeds_;
    space->setStateSamplerAllocator([seeds](const ob::StateSpace* s) {
      return std::make_shared<SeededSampler>(s, seeds->next());
    });
    build(space);
    ob::ScopedState<> start(space), goal(space);
    start[0] = scene.start.x(), start[1] = scene.start.y();
    goal[0] = scene.goal.x(), goal[1] = scene.goal.y();
    setup_->setStartAndGoalStates(start, goal, scene.goal_tolerance);
    setup_->setup();
  }
  std::vector<Waypoint> waypoints(const og::PathGeometric& path) const override {
    std::vector<Point2> xy;
    for (std::size_t k = 0; k < path.getStateCount(); ++k) {
      const double* v = path.getState(k)->as<ob::RealVectorStateSpace::StateType>()->values;
      xy.emplace_back(v[0], v[1]);
    }
    return timeAtSpeed(xy, speed_);
  }
  bool spaceTime() const override { return false; }

 private:
  double speed_;
};

class SpaceTimeProblem final
    : public FieldProblem<SpaceTimeField, SpaceTimeValidityChecker, SpaceTimeMotionValidator> {
 public:
  SpaceTimeProblem(const Scene& scene, const std::vector<std::vector<MovingObstacle>>& spaces) {
    for (const std::vector<MovingObstacle>& method : spaces) {
      fields_.push_back(
          std::make_shared<SpaceTimeField>(method, scene.separation, scene.speed, scene.horizon));
    }
    auto space = std::make_shared<SpaceTimeStateSpace>(scene.x0, scene.x1, scene.y0, scene.y1,
                                                       scene.horizon, scene.speed);
    std::shared_ptr<SeedSequence> seeds = seeds_;
    const Point2 start = scene.start, goal = scene.goal;
    space->setStateSamplerAllocator([seeds, start, goal](const ob::StateSpace* s) {
      return std::make_shared<SpaceTimeSampler>(s, start, goal, seeds->next());
    });
    build(space, scene.speed);
    ob::ScopedState<> s0(space);
    s0[0] = scene.start.x(), s0[1] = scene.start.y(), s0[2] = 0.0;
    setup_->addStartState(s0);
    goal_ = std::make_shared<SpaceTimeGoal>(setup_->getSpaceInformation(), scene.start, scene.goal,
                                            scene.goal_tolerance, seeds_);
    setup_->setGoal(goal_);
    setup_->setup();
  }
  std::vector<Waypoint> waypoints(const og::PathGeometric& path) const override {
    std::vector<Waypoint> timed;
    for (std::size_t k = 0; k < path.getStateCount(); ++k) {
      const double* v = path.getState(k)->as<ob::RealVectorStateSpace::StateType>()->values;
      timed.push_back({Point2(v[0], v[1]), v[2]});
    }
    return timed;
  }
  bool spaceTime() const override { return true; }

 protected:
  void restartGoal() override { goal_->reseed(); }

 private:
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

}  // namespace obspace::planning
