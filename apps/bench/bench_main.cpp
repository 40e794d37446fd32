// obspace_bench: time per polygon of each generator, the KDE alone, and batched coverage.
// Run: build/bin/obspace_bench --benchmark_min_time=0.5

#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>

#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/obstacle_space.hpp>

#include "test_util.hpp"

namespace {

using namespace obspace;

using test::mixture;  // the skewed two-lobe mixture the tests use (tests/support)

void generator(benchmark::State& state, const char* name) {
  const Samples samples(mixture(state.range(0), 7));
  const GeneratorPtr g = makeGenerator(name);
  for (auto _ : state)
    benchmark::DoNotOptimize(g->generateSpace(samples, 0.9));
  state.SetLabel(name);
}

// multi where it splits: three separated lobes (the behavior family's departure routes), so the
// time includes k-means for k = 2, 3, the allocation and one base call per part.
void multiSplit(benchmark::State& state, const char* name) {
  const Eigen::Index n = state.range(0);
  PointMatrix p(n, 2);
  const PointMatrix lobe = mixture(n, 9);
  for (Eigen::Index i = 0; i < n; ++i)
    p.row(i) = lobe.row(i) + Eigen::RowVector2d(200.0 * (i % 3), 80.0 * ((i % 3) == 1));
  const Samples samples(p);
  const GeneratorPtr g = makeGenerator(name);
  std::size_t parts = 0;
  for (auto _ : state)
    parts = g->generateSpace(samples, 0.9).size();
  state.SetLabel(std::string(name) + ", " + std::to_string(parts) + " parts");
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

// nn with a shipped motion model (paper: the paper's network; family: the whitened support-output
// network of issue 12): `batch` spaces per call (time per space = Time / batch), on 1 or 2
// LibTorch threads.
void nn(benchmark::State& state, const char* protocol) {
  const auto path = shippedModelPath("motion", protocol);
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("no shipped model");
    return;
  }
  const TorchProcess torch(static_cast<int>(state.range(1)));
  const NnModelPtr model = NnModel::load(path);
  const int batch = static_cast<int>(state.range(0));
  std::vector<Samples> sets;
  for (int k = 0; k < batch; ++k)
    sets.emplace_back(mixture(100, 100 + k));
  std::vector<const Samples*> ptrs;
  for (const Samples& s : sets)
    ptrs.push_back(&s);
  const std::vector<double> alphas(static_cast<std::size_t>(batch), 0.9);
  int repaired = 0;
  model->generate(ptrs, alphas);  // warm-up: LibTorch's first large allocations
  for (auto _ : state) {
    repaired = 0;
    benchmark::DoNotOptimize(model->generate(ptrs, alphas, true, &repaired));
  }
  state.SetItemsProcessed(state.iterations() * batch);
  state.counters["repaired"] = repaired;  // outputs that needed the convex-hull repair, per call
}

// nn's generator with the shipped motion family model as an ensemble of `members` copies (the
// time of members forward passes and the Minkowski means; the values do not matter): 256 spaces
// per call on 2 LibTorch threads, fit check on, as evaluate and the scene runner batch them.
void nnEnsemble(benchmark::State& state) {
  const auto path = shippedModelPath("motion", "family");
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("no shipped model");
    return;
  }
  const TorchProcess torch(2);
  const NnModelPtr model = NnModel::load(path);
  const NnGenerator gen(std::vector<NnModelPtr>(static_cast<std::size_t>(state.range(0)), model));
  std::vector<Samples> sets;
  for (int k = 0; k < 256; ++k)
    sets.emplace_back(mixture(100, 100 + k));
  std::vector<const Samples*> ptrs;
  for (const Samples& s : sets)
    ptrs.push_back(&s);
  gen.generateSpaces(ptrs, 0.9);  // warm-up
  for (auto _ : state)
    benchmark::DoNotOptimize(gen.generateSpaces(ptrs, 0.9));
  state.SetItemsProcessed(state.iterations() * 256);
}

}  // namespace

BENCHMARK(nnEnsemble)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(nn, paper, "paper")
    ->Args({1, 1})
    ->Args({256, 1})
    ->Args({256, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(nn, family, "family")
    ->Args({1, 1})
    ->Args({256, 1})
    ->Args({256, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, bb, "bb")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, ilp, "ilp")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, expert, "expert")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, optimal, "optimal")
    ->Arg(100)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, gauss, "gauss")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generator, multi, "multi")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(multiSplit, multi, "multi")->Arg(100)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(multiSplit, multi_gauss, "multi-gauss")
    ->Arg(100)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(kde)
    ->Args({100, 128})
    ->Args({2000, 128})
    ->Args({2000, 256})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(coverage)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
