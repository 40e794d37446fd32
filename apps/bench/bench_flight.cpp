// Flight benchmarks (issue 24, "flights at scale"): one Box2D flight of a straight 9 km plan at
// 30 m/s (a 0.05 s step: about 6,000 steps) across the 10 km x 10 km airspace among N standing
// obstacles placed uniformly at random, with bodies only near the ego (the default) or every
// obstacle a body all flight (FlightConfig::activation = 0: the flights before issue 24); and with
// 200 moving obstacles among them. Run with obspace_bench --benchmark_filter=flight.

#include <random>

#include <benchmark/benchmark.h>

#include <obspace/experiments/flight.hpp>

namespace {

using namespace obspace;
using namespace obspace::experiments;

std::vector<ObstacleTrack> airspaceTracks(int standing, int moving) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> u(-4900.0, 4900.0), v(-40.0, 40.0);
  std::vector<ObstacleTrack> tracks;
  for (int k = 0; k < standing; ++k) {
    ObstacleTrack t;
    t.positions = {Point2(u(rng), u(rng))};
    tracks.push_back(t);
  }
  for (int k = 0; k < moving; ++k) {  // straight at up to 40 m/s each way, a position a second
    ObstacleTrack t;
    const Point2 p0(u(rng), u(rng)), vel(v(rng), v(rng));
    for (int s = 0; s <= 400; ++s)
      t.positions.push_back(p0 + static_cast<double>(s) * vel);
    tracks.push_back(t);
  }
  return tracks;
}

void flightCase(benchmark::State& state, int moving, double activation) {
  const std::vector<ObstacleTrack> tracks =
      airspaceTracks(static_cast<int>(state.range(0)), moving);
  const std::vector<Waypoint> plan = timeAtSpeed({Point2(-4500, 0), Point2(4500, 0)}, 30.0);
  FlightConfig c;
  c.separation = 10.0;
  c.acceleration = 6.0;
  c.goal_tolerance = 40.0;
  c.activation = activation;
  double steps = 0.0;
  for (auto _ : state) {
    const FlightResult r = flyEpisode(plan, tracks, c);
    steps = r.duration / c.step;
    benchmark::DoNotOptimize(r.min_distance);
  }
  state.counters["steps"] = steps;
  state.counters["obstacles"] = static_cast<double>(tracks.size());
}

void flightStanding(benchmark::State& state) {
  flightCase(state, 0, FlightConfig{}.activation);
}
void flightStandingAllBodies(benchmark::State& state) {
  flightCase(state, 0, 0.0);
}
void flightWithMoving(benchmark::State& state) {
  flightCase(state, 200, FlightConfig{}.activation);
}

}  // namespace

BENCHMARK(flightStanding)
    ->Name("flight/standing")
    ->Arg(20)
    ->Arg(1000)
    ->Arg(5000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(flightStandingAllBodies)
    ->Name("flight/standing_all_bodies")
    ->Arg(20)
    ->Arg(1000)
    ->Arg(5000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(flightWithMoving)
    ->Name("flight/standing_and_200_moving")
    ->Arg(5000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond);
