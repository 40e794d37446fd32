// Uses obspace as a planner's collision layer in plain OMPL code (component collision only): two
// obstacle spaces from the bb generator, an FCL field, obspace's validity checker and swept motion
// validator, RRTConnect.

#include <iostream>
#include <random>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <obspace/collision/collision.hpp>
#include <obspace/obstacle_space/obstacle_space.hpp>

int main() {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<obspace::ConvexPolygon> spaces;
  for (const double cx : {-3.0, 3.0}) {
    obspace::PointMatrix pts(100, 2);
    for (int i = 0; i < 100; ++i)
      pts.row(i) << cx + 0.5 * z(rng), 3.0 * z(rng);
    spaces.push_back(obspace::makeGenerator("bb")->generate(obspace::Samples(pts), 0.9));
  }
  auto field = std::make_shared<obspace::planning::ObstacleField>(spaces, 0.3);
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
  space->setBounds(-10.0, 10.0);
  ompl::geometric::SimpleSetup ss(space);
  auto si = ss.getSpaceInformation();
  si->setStateValidityChecker(std::make_shared<obspace::planning::FieldValidityChecker>(si, field));
  si->setMotionValidator(std::make_shared<obspace::planning::SweptMotionValidator>(si, field));
  ompl::base::ScopedState<> start(space), goal(space);
  start[0] = -8, start[1] = 0, goal[0] = 8, goal[1] = 0;
  ss.setStartAndGoalStates(start, goal);
  ss.setPlanner(std::make_shared<ompl::geometric::RRTConnect>(si));
  if (ss.solve(5.0) != ompl::base::PlannerStatus::EXACT_SOLUTION) {
    std::cerr << "consumer: no plan\n";
    return 1;
  }
  auto& path = ss.getSolutionPath();
  path.interpolate(500);
  for (const auto* s : path.getStates()) {
    const double* v = s->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    if (field->clearance(obspace::Point2(v[0], v[1])) < -1e-9) {
      std::cerr << "consumer: the plan enters an obstacle space\n";
      return 1;
    }
  }
  std::cout << "consumer: planned " << path.length() << " m around " << spaces.size()
            << " obstacle spaces\n";
  return 0;
}
