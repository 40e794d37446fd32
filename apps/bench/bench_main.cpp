// obspace_bench: time per polygon of each generator, the KDE alone, and batched coverage.
// Run: build/bin/obspace_bench --benchmark_min_time=0.5

#include <random>

#include <benchmark/benchmark.h>

#include <obspace/obstacle_space/obstacle_space.hpp>

namespace {

using namespace obspace;

// A skewed two-lobe mixture [m], like the example distributions: not Gaussian.
PointMatrix mixture(Eigen::Index n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  std::bernoulli_distribution lobe(0.35);
  PointMatrix p(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool second = lobe(rng);
    const double a = z(rng), b = z(rng);
    p(i, 0) = second ? 30.0 + 6.0 * a : 10.0 * a + 3.0 * b;
    p(i, 1) = second ? 12.0 + 4.0 * b : 2.0 * a + 5.0 * b;
  }
  return p;
}

void generator(benchmark::State& state, const char* name) {
  const Samples samples(mixture(state.range(0), 7));
  const GeneratorPtr g = makeGenerator(name);
  for (auto _ : state)
    benchmark::DoNotOptimize(g->generate(samples, 0.9));
  state.SetLabel(name);
}

void kde(benchmark::State& state) {
  const Samples samples(mixture(state.range(0), 7));
  KdeOptions options;
  options.grid_size = static_cast<int>(state.range(1));
  for (auto _ : state)
    benchmark::DoNotOptimize(KdeGrid(samples, Frame::axisAligned(), options));
}

void coverage(benchmark::State& state) {
  const PointMatrix truth = mixture(100000, 11);
  const ConvexPolygon box =
      ConvexPolygon::parallelogram(Point2(-10, -8), Point2(35, 5), Point2(-4, 22));
  for (auto _ : state)
    benchmark::DoNotOptimize(box.coverage(truth));
  state.SetItemsProcessed(state.iterations() * truth.rows());
}

}  // namespace

BENCHMARK_CAPTURE(generator, bb, "bb")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, ilp, "ilp")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, expert, "expert")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, optimal, "optimal")
    ->Arg(100)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, gauss, "gauss")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK(kde)
    ->Args({100, 128})
    ->Args({2000, 128})
    ->Args({2000, 256})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(coverage)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
