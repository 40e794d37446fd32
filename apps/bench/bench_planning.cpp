// Planning benchmarks: OMPL validity and motion checks per second over obstacle spaces, planar
// (exact 2-D) and in space-time (FCL), straight and along Dubins curves (one core). Run with
// obspace_bench --benchmark_filter=check.

#include <numbers>
#include <random>

#include <benchmark/benchmark.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsSqrtApprox.h>

#include <obspace/collision/collision.hpp>
#include <obspace/collision/dubins.hpp>
#include <obspace/collision/neighbours.hpp>
#include <obspace/collision/spacetime.hpp>

namespace {

using namespace obspace;
using namespace obspace::collision;

// n rotated rectangles, 5 to 15 m a side, centres uniform in [-0.9 half, 0.9 half]^2, shifted
// dx east: 20 with half 100 is the 200 m x 200 m world of the 20-obstacle checks, and the growth
// cases keep that density in a world of half-side halfSide(n).
std::vector<ConvexPolygon> rectangles(std::mt19937_64& rng, int n = 20, double half = 100.0,
                                      double dx = 0.0) {
  std::uniform_real_distribution<double> u(-0.9 * half, 0.9 * half), side(5.0, 15.0),
      angle(0.0, std::numbers::pi);
  std::vector<ConvexPolygon> out;
  for (int k = 0; k < n; ++k) {
    const double a = angle(rng), w = side(rng), h = side(rng);
    const Point2 c(u(rng), u(rng)), e1(w * std::cos(a), w * std::sin(a)),
        e2(-h * std::sin(a), h * std::cos(a));
    out.push_back(ConvexPolygon::parallelogram(c - 0.5 * (e1 + e2) + Point2(dx, 0.0), e1, e2));
  }
  return out;
}

double halfSide(int n) {
  return 100.0 * std::sqrt(n / 20.0);
}

using Segments = std::vector<std::pair<ompl::base::ScopedState<>, ompl::base::ScopedState<>>>;

// Times the validator's checkMotion over the segments in turn; reports checks per second.
void timeMotions(benchmark::State& state, const ompl::base::MotionValidator& motion,
                 const Segments& segments) {
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& [a, b] = segments[k++ % segments.size()];
    benchmark::DoNotOptimize(motion.checkMotion(a.get(), b.get()));
  }
  state.counters["checks/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}

void planarValidity(benchmark::State& state) {
  std::mt19937_64 rng(1);
  auto field = std::make_shared<ObstacleField>(rectangles(rng), 2.0);
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
  space->setBounds(-100.0, 100.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  FieldValidityChecker checker(si, field);
  std::vector<ompl::base::ScopedState<>> states;
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  for (int k = 0; k < 4096; ++k) {
    states.emplace_back(space);
    states.back()[0] = u(rng), states.back()[1] = u(rng);
  }
  std::size_t k = 0, valid = 0;
  for (auto _ : state)
    valid += checker.isValid(states[k++ % states.size()].get());
  state.counters["checks/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.counters["valid share"] = static_cast<double>(valid) / state.iterations();
}

void planarMotion(benchmark::State& state) {
  std::mt19937_64 rng(2);
  auto field = std::make_shared<ObstacleField>(rectangles(rng), 2.0);
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
  space->setBounds(-100.0, 100.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<FieldValidityChecker>(si, field));
  SweptMotionValidator motion(si, field);
  Segments segments;
  std::uniform_real_distribution<double> u(-95.0, 95.0), d(-7.0, 7.0);
  for (int k = 0; k < 2048; ++k) {
    ompl::base::ScopedState<> a(space), b(space);
    a[0] = u(rng), a[1] = u(rng), b[0] = a[0] + d(rng), b[1] = a[1] + d(rng);
    segments.emplace_back(a, b);
  }
  timeMotions(state, motion, segments);
}

// The planar checks at n obstacles (state.range(0)) at a fixed density (issue 24's growth).
void planarValidityAt(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double half = halfSide(n);
  std::mt19937_64 rng(1);
  const ObstacleField field(rectangles(rng, n, half), 2.0);
  std::uniform_real_distribution<double> u(-half, half);
  std::vector<Point2> points;
  for (int k = 0; k < 4096; ++k)
    points.emplace_back(u(rng), u(rng));
  std::size_t k = 0, valid = 0;
  for (auto _ : state)
    valid += field.isFree(points[k++ % points.size()]);
  state.counters["checks/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  state.counters["valid share"] = static_cast<double>(valid) / state.iterations();
}

void planarMotionAt(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double half = halfSide(n);
  std::mt19937_64 rng(2);
  const ObstacleField field(rectangles(rng, n, half), 2.0);
  std::uniform_real_distribution<double> u(-0.95 * half, 0.95 * half), d(-7.0, 7.0);
  std::vector<std::pair<Point2, Point2>> segments;
  for (int k = 0; k < 2048; ++k) {
    const Point2 a(u(rng), u(rng));
    segments.emplace_back(a, a + Point2(d(rng), d(rng)));
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& [a, b] = segments[k++ % segments.size()];
    benchmark::DoNotOptimize(field.isSegmentFree(a, b));
  }
  state.counters["checks/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}

// Building the planar field (boxes and grid) of n obstacles; "bytes/part": what the field holds
// (ObstacleField::memoryBytes: its copies of the polygons, boxes and grid) over its parts.
void planarBuildAt(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937_64 rng(3);
  const std::vector<ConvexPolygon> parts = rectangles(rng, n, halfSide(n));
  state.counters["bytes/part"] =
      static_cast<double>(ObstacleField(parts, 2.0).memoryBytes()) / static_cast<double>(n);
  for (auto _ : state)
    benchmark::DoNotOptimize(ObstacleField(parts, 2.0).partCount());
  state.counters["parts"] = n;
}

// n obstacles (the rectangles of a world of half-side halfSide(n)) moving 30 m east over 60 s and
// growing 2% a slice, a slice every 5 s (12 tubes an obstacle); 20: the 240 tubes of the
// check/spacetime_* cases.
std::vector<MovingObstacle> movingObstacles(int n) {
  std::mt19937_64 rng(3);
  const std::vector<ConvexPolygon> start = rectangles(rng, n, halfSide(n));
  std::vector<MovingObstacle> obstacles(start.size());
  for (int k = 0; k <= 12; ++k) {
    for (std::size_t i = 0; i < start.size(); ++i) {
      obstacles[i].times.push_back(5.0 * k);
      obstacles[i].spaces.push_back(start[i].transformed(
          Eigen::Matrix2d::Identity() * (1.0 + 0.02 * k), Point2(2.5 * k, 0.0)));
    }
  }
  return obstacles;
}

std::shared_ptr<const SpaceTimeField> movingField(int n = 20) {
  return std::make_shared<SpaceTimeField>(movingObstacles(n), 2.0, 5.0, 60.0);
}

// Space-time validity at n moving obstacles (the world of halfSide(n), 60 s), the states drawn
// in the central square of half-side window (0: the whole world).
void spaceTimeValidityCase(benchmark::State& state, int n, double window = 0.0) {
  auto field = movingField(n);
  const double half = halfSide(n), reach = window > 0.0 ? window : half;
  auto space = std::make_shared<SpaceTimeStateSpace>(-half, half, -half, half, 60.0, 5.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  SpaceTimeValidityChecker checker(si, field);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-reach, reach), t(0.0, 60.0);
  std::vector<ompl::base::ScopedState<>> states;
  for (int k = 0; k < 4096; ++k) {
    states.emplace_back(space);
    states.back()[0] = u(rng), states.back()[1] = u(rng), states.back()[2] = t(rng);
  }
  std::size_t k = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(checker.isValid(states[k++ % states.size()].get()));
  state.counters["checks/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}

// Straight space-time motions 2 s long, up to 7 m each way, at n moving obstacles (starts in the
// central square of half-side 0.95 window; 0: the whole world).
void spaceTimeMotionCase(benchmark::State& state, int n, double window = 0.0) {
  auto field = movingField(n);
  const double half = halfSide(n), reach = window > 0.0 ? window : half;
  auto space = std::make_shared<SpaceTimeStateSpace>(-half, half, -half, half, 60.0, 5.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<SpaceTimeValidityChecker>(si, field));
  SpaceTimeMotionValidator motion(si, field, 5.0);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.95 * reach, 0.95 * reach), d(-7.0, 7.0), t(0.0, 55.0);
  Segments segments;
  for (int k = 0; k < 2048; ++k) {
    ompl::base::ScopedState<> a(space), b(space);
    a[0] = u(rng), a[1] = u(rng), a[2] = t(rng);
    b[0] = a[0] + d(rng), b[1] = a[1] + d(rng), b[2] = a[2] + 2.0;  // within the speed bound
    segments.emplace_back(a, b);
  }
  timeMotions(state, motion, segments);
}

void spaceTimeValidity(benchmark::State& state) {
  spaceTimeValidityCase(state, 20);
}
void spaceTimeMotion(benchmark::State& state) {
  spaceTimeMotionCase(state, 20);
}
void spaceTimeValidityAt(benchmark::State& state) {
  spaceTimeValidityCase(state, static_cast<int>(state.range(0)));
}
void spaceTimeMotionAt(benchmark::State& state) {
  spaceTimeMotionCase(state, static_cast<int>(state.range(0)));
}
// The same with every query in the 20-obstacle world's 200 m x 200 m about the centre: what the
// index costs when the data a query reads stays in the caches (a planner's tree grows locally),
// against the whole world's random queries, which read memory at random.
void spaceTimeValidityLocalAt(benchmark::State& state) {
  spaceTimeValidityCase(state, static_cast<int>(state.range(0)), 100.0);
}
void spaceTimeMotionLocalAt(benchmark::State& state) {
  spaceTimeMotionCase(state, static_cast<int>(state.range(0)), 100.0);
}

// Building the space-time field of n moving obstacles (part matches, tubes, their boxes and
// grids); "bytes/obstacle": SpaceTimeField::memoryBytes (13 slices' spaces, 12 tubes) over n.
void spaceTimeBuildAt(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<MovingObstacle> obstacles = movingObstacles(n);
  state.counters["bytes/obstacle"] =
      static_cast<double>(SpaceTimeField(obstacles, 2.0, 5.0, 60.0).memoryBytes()) / n;
  for (auto _ : state)
    benchmark::DoNotOptimize(SpaceTimeField(obstacles, 2.0, 5.0, 60.0).shapeCount());
  state.counters["obstacles"] = n;
}

// Dubins motions (turning radius 5 m) between random states 3 to 10 m apart, checked along their
// arcs (pieces with a chord deviation of at most 10% of the 2 m radius).
void dubinsMotion(benchmark::State& state) {
  std::mt19937_64 rng(6);
  auto field = std::make_shared<ObstacleField>(rectangles(rng), 2.0);
  auto space = std::make_shared<DubinsSpace>(5.0);
  ompl::base::RealVectorBounds b(2);
  b.setLow(-100.0), b.setHigh(100.0);
  space->setBounds(b);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<FieldValidityChecker>(si, field));
  SweptMotionValidator motion(si, field);
  std::uniform_real_distribution<double> u(-95.0, 95.0), d(3.0, 10.0),
      h(-std::numbers::pi, std::numbers::pi);
  Segments segments;
  for (int k = 0; k < 2048; ++k) {
    ompl::base::ScopedState<> a(space), c(space);
    auto* sa = a->as<ompl::base::SE2StateSpace::StateType>();
    auto* sc = c->as<ompl::base::SE2StateSpace::StateType>();
    const double dir = h(rng), len = d(rng);
    sa->setXY(u(rng), u(rng)), sa->setYaw(h(rng));
    sc->setXY(sa->getX() + len * std::cos(dir), sa->getY() + len * std::sin(dir));
    sc->setYaw(h(rng));
    segments.emplace_back(a, c);
  }
  timeMotions(state, motion, segments);
}

// The same Dubins motions in (x, y, heading, t) among n moving obstacles, flown in 2 s at speeds
// within the bounds [1, 20] m/s.
void dubinsSpaceTimeMotionCase(benchmark::State& state, int n) {
  auto field = movingField(n);
  const double half = halfSide(n);
  auto space = std::make_shared<DubinsSpaceTime>(-half, half, -half, half, 60.0, 5.0, 20.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<SpaceTimeValidityChecker>(si, field));
  const SpaceTimeView view(*space);
  SpaceTimeMotionValidator motion(si, field, SpeedBounds{1.0, 20.0}, view);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.95 * half, 0.95 * half), d(3.0, 10.0), t(0.0, 55.0),
      h(-std::numbers::pi, std::numbers::pi);
  Segments segments;
  for (int k = 0; k < 2048; ++k) {
    ompl::base::ScopedState<> a(space), c(space);
    const Point2 p(u(rng), u(rng));
    const double dir = h(rng), len = d(rng), ta = t(rng);
    view.place(a.get(), p, h(rng), ta);
    view.place(c.get(), p + len * Point2(std::cos(dir), std::sin(dir)), h(rng), ta + 2.0);
    segments.emplace_back(a, c);
  }
  timeMotions(state, motion, segments);
}

void dubinsSpaceTimeMotion(benchmark::State& state) {
  dubinsSpaceTimeMotionCase(state, 20);
}
void dubinsSpaceTimeMotionAt(benchmark::State& state) {
  dubinsSpaceTimeMotionCase(state, static_cast<int>(state.range(0)));
}

// STRRTstar's neighbour queries in (x, y, heading, t): the 8 nearest by Dubins space-time
// distance among N random states (a 2 km x 2 km world, 120 s, turn radius 187.5 m, 90 m/s), with
// the exact structure (LowerBoundNeighbours) or OMPL's default for a non-metric space
// (NearestNeighborsSqrtApprox: nearestK scans every element).
template <bool kExact>
void dubinsNeighbours(benchmark::State& state) {
  auto space = std::make_shared<DubinsSpaceTime>(-1000, 1000, -1000, 1000, 120.0, 187.5, 90.0);
  const SpaceTimeView view(*space);
  std::unique_ptr<ompl::NearestNeighbors<ompl::base::State*>> nn;
  if constexpr (kExact) {
    nn = std::make_unique<LowerBoundNeighbours<ompl::base::State*, 5>>(
        [&space](ompl::base::State* const& s) { return dubinsKey(*space, s); }, dubinsBound);
  } else {
    nn = std::make_unique<ompl::NearestNeighborsSqrtApprox<ompl::base::State*>>();
  }
  nn->setDistanceFunction([&](ompl::base::State* const& a, ompl::base::State* const& b) {
    return space->distance(a, b);
  });
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1000.0, 1000.0), t(0.0, 120.0),
      h(-std::numbers::pi, std::numbers::pi);
  std::vector<ompl::base::State*> states;
  for (std::int64_t k = 0; k < state.range(0) + 256; ++k) {
    states.push_back(space->allocState());
    view.place(states.back(), Point2(u(rng), u(rng)), h(rng), t(rng));
    if (k < state.range(0))
      nn->add(states.back());
  }
  std::vector<ompl::base::State*> found;
  std::size_t q = 0;
  for (auto _ : state) {
    nn->nearestK(states[static_cast<std::size_t>(state.range(0)) + q++ % 256], 8, found);
    benchmark::DoNotOptimize(found.data());
  }
  state.counters["queries/s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
  for (ompl::base::State* s : states)
    space->freeState(s);
}

}  // namespace

BENCHMARK(dubinsNeighbours<true>)
    ->Name("neighbours/dubins_spacetime_k8/exact")
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000);
BENCHMARK(dubinsNeighbours<false>)
    ->Name("neighbours/dubins_spacetime_k8/ompl_sqrt_approx")
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000);
BENCHMARK(dubinsMotion)->Name("check/dubins_motion_20");
BENCHMARK(dubinsSpaceTimeMotion)->Name("check/dubins_spacetime_motion_20x12");
BENCHMARK(planarValidity)->Name("check/planar_validity_20");
BENCHMARK(planarMotion)->Name("check/planar_motion_20");
BENCHMARK(planarValidityAt)
    ->Name("growth/planar_validity")
    ->Arg(20)
    ->Arg(200)
    ->Arg(2000)
    ->Arg(20000);
BENCHMARK(planarMotionAt)->Name("growth/planar_motion")->Arg(20)->Arg(200)->Arg(2000)->Arg(20000);
BENCHMARK(planarBuildAt)->Name("growth/planar_build")->Arg(20)->Arg(200)->Arg(2000)->Arg(20000);
BENCHMARK(spaceTimeValidity)->Name("check/spacetime_validity_20x12");
BENCHMARK(spaceTimeValidityAt)
    ->Name("growth/spacetime_validity")
    ->Arg(20)
    ->Arg(200)
    ->Arg(2000)
    ->Arg(20000);
BENCHMARK(spaceTimeMotionAt)
    ->Name("growth/spacetime_motion")
    ->Arg(20)
    ->Arg(200)
    ->Arg(2000)
    ->Arg(20000);
BENCHMARK(spaceTimeValidityLocalAt)
    ->Name("growth/spacetime_validity_local")
    ->Arg(20)
    ->Arg(200)
    ->Arg(2000)
    ->Arg(20000);
BENCHMARK(spaceTimeMotionLocalAt)
    ->Name("growth/spacetime_motion_local")
    ->Arg(20)
    ->Arg(200)
    ->Arg(2000)
    ->Arg(20000);
BENCHMARK(dubinsSpaceTimeMotionAt)
    ->Name("growth/dubins_spacetime_motion")
    ->Arg(20)
    ->Arg(200)
    ->Arg(2000)
    ->Arg(20000);
BENCHMARK(spaceTimeBuildAt)
    ->Name("growth/spacetime_build")
    ->Arg(20)
    ->Arg(200)
    ->Arg(2000)
    ->Arg(20000);
BENCHMARK(spaceTimeMotion)->Name("check/spacetime_motion_20x12");
