// Planning benchmarks: OMPL validity and motion checks per second over obstacle spaces as FCL
// shapes, planar and in space-time (one core). Run with obspace_bench --benchmark_filter=check.

#include <numbers>
#include <random>

#include <benchmark/benchmark.h>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <obspace/collision/collision.hpp>
#include <obspace/collision/spacetime.hpp>

namespace {

using namespace obspace;
using namespace obspace::planning;

// 20 rotated rectangles, 5 to 15 m a side, in a 200 m x 200 m world.
std::vector<ConvexPolygon> rectangles(std::mt19937_64& rng, double dx = 0.0) {
  std::uniform_real_distribution<double> u(-90.0, 90.0), side(5.0, 15.0),
      angle(0.0, std::numbers::pi);
  std::vector<ConvexPolygon> out;
  for (int k = 0; k < 20; ++k) {
    const double a = angle(rng), w = side(rng), h = side(rng);
    const Point2 c(u(rng), u(rng)), e1(w * std::cos(a), w * std::sin(a)),
        e2(-h * std::sin(a), h * std::cos(a));
    out.push_back(ConvexPolygon::parallelogram(c - 0.5 * (e1 + e2) + Point2(dx, 0.0), e1, e2));
  }
  return out;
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

// 20 obstacles moving 30 m east over 60 s, a slice every 5 s (240 tubes).
std::shared_ptr<const SpaceTimeField> movingField() {
  std::mt19937_64 rng(3);
  const std::vector<ConvexPolygon> start = rectangles(rng);
  std::vector<MovingObstacle> obstacles(start.size());
  for (int k = 0; k <= 12; ++k) {
    for (std::size_t i = 0; i < start.size(); ++i) {
      obstacles[i].times.push_back(5.0 * k);
      obstacles[i].spaces.push_back(start[i].transformed(
          Eigen::Matrix2d::Identity() * (1.0 + 0.02 * k), Point2(2.5 * k, 0.0)));
    }
  }
  return std::make_shared<SpaceTimeField>(obstacles, 2.0, 5.0, 60.0);
}

void spaceTimeValidity(benchmark::State& state) {
  auto field = movingField();
  auto space = std::make_shared<SpaceTimeStateSpace>(-100, 100, -100, 100, 60.0, 5.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  SpaceTimeValidityChecker checker(si, field);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-100.0, 100.0), t(0.0, 60.0);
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

void spaceTimeMotion(benchmark::State& state) {
  auto field = movingField();
  auto space = std::make_shared<SpaceTimeStateSpace>(-100, 100, -100, 100, 60.0, 5.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<SpaceTimeValidityChecker>(si, field));
  SpaceTimeMotionValidator motion(si, field, 5.0);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-95.0, 95.0), d(-7.0, 7.0), t(0.0, 55.0);
  Segments segments;
  for (int k = 0; k < 2048; ++k) {
    ompl::base::ScopedState<> a(space), b(space);
    a[0] = u(rng), a[1] = u(rng), a[2] = t(rng);
    b[0] = a[0] + d(rng), b[1] = a[1] + d(rng), b[2] = a[2] + 2.0;  // within the speed bound
    segments.emplace_back(a, b);
  }
  timeMotions(state, motion, segments);
}

}  // namespace

BENCHMARK(planarValidity)->Name("check/planar_validity_20");
BENCHMARK(planarMotion)->Name("check/planar_motion_20");
BENCHMARK(spaceTimeValidity)->Name("check/spacetime_validity_20x12");
BENCHMARK(spaceTimeMotion)->Name("check/spacetime_motion_20x12");
