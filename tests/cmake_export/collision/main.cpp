// Uses obspace as a planner's collision layer in plain OMPL code (component collision only): two
// obstacle spaces from the bb generator, obspace's field, validity checker and swept motion
// validator, RRTConnect, first in the plane, then for a fixed-wing vehicle in a Dubins state
// space (obspace's DubinsSpace, a DubinsStateSpace), its motions checked along their arcs.

#include <iostream>
#include <random>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <obspace/collision/collision.hpp>
#include <obspace/collision/dubins.hpp>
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
  auto field = std::make_shared<obspace::collision::ObstacleField>(spaces, 0.3);
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
  space->setBounds(-10.0, 10.0);
  ompl::geometric::SimpleSetup ss(space);
  auto si = ss.getSpaceInformation();
  si->setStateValidityChecker(
      std::make_shared<obspace::collision::FieldValidityChecker>(si, field));
  si->setMotionValidator(std::make_shared<obspace::collision::SweptMotionValidator>(si, field));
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

  // The same field for a Dubins vehicle (turning radius 1 m).
  auto dubins = std::make_shared<obspace::collision::DubinsSpace>(1.0);
  ompl::base::RealVectorBounds bounds(2);
  bounds.setLow(-10.0), bounds.setHigh(10.0);
  dubins->setBounds(bounds);
  ompl::geometric::SimpleSetup ds(dubins);
  auto dsi = ds.getSpaceInformation();
  dsi->setStateValidityChecker(
      std::make_shared<obspace::collision::FieldValidityChecker>(dsi, field));
  dsi->setMotionValidator(std::make_shared<obspace::collision::SweptMotionValidator>(dsi, field));
  ompl::base::ScopedState<> s0(dubins), s1(dubins);
  s0->as<ompl::base::SE2StateSpace::StateType>()->setXY(-8, 0);
  s1->as<ompl::base::SE2StateSpace::StateType>()->setXY(8, 0);
  ds.setStartAndGoalStates(s0, s1, 0.2);
  ds.setPlanner(std::make_shared<ompl::geometric::RRTConnect>(dsi));
  if (!ds.solve(5.0) || !ds.haveExactSolutionPath()) {
    std::cerr << "consumer: no Dubins plan\n";
    return 1;
  }
  auto& curve = ds.getSolutionPath();
  curve.interpolate(2000);  // dense states along the arcs
  for (const auto* s : curve.getStates()) {
    const auto* v = s->as<ompl::base::SE2StateSpace::StateType>();
    if (field->clearance(obspace::Point2(v->getX(), v->getY())) < -1e-9) {
      std::cerr << "consumer: the Dubins plan enters an obstacle space\n";
      return 1;
    }
  }
  std::cout << "consumer: planned a " << curve.length() << " m Dubins path\n";
  return 0;
}
