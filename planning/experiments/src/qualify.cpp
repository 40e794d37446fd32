#include <obspace/experiments/qualify.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/parallel.hpp>
#include <obspace/scenarios/family.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace obspace::experiments {

using namespace obspace::scenarios;  // families, streams and protocols

namespace {

// Task t's visible set at alpha index a: a count in the model's accepted range (or spec.samples),
// drawn without repeats from the pool of its instance by a partial Fisher-Yates draw.
Samples visibleSet(const FitSpec& spec, const PointMatrix& pool, int t, std::size_t a,
                   Eigen::Index lo, Eigen::Index hi) {
  Rng rng(streamSeed("qualify/visible", spec.seed, static_cast<std::uint64_t>(t) * 64 + a));
  const Eigen::Index n =
      hi > 0 ? std::uniform_int_distribution<Eigen::Index>(lo, hi)(rng) : spec.samples;
  std::vector<Eigen::Index> index(static_cast<std::size_t>(pool.rows()));
  std::iota(index.begin(), index.end(), Eigen::Index{0});
  PointMatrix v(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto j = std::uniform_int_distribution<Eigen::Index>(i, pool.rows() - 1)(rng);
    std::swap(index[static_cast<std::size_t>(i)], index[static_cast<std::size_t>(j)]);
    v.row(i) = pool.row(index[static_cast<std::size_t>(i)]);
  }
  return Samples(v);
}

// Every task's in-sample coverage at alpha index a, the model's spaces made in batches of 256.
std::vector<double> heldCoverage(const NnModel& model, const FitSpec& spec,
                                 const std::vector<PointMatrix>& pools, std::size_t a,
                                 double alpha) {
  const auto [lo, hi] = model.acceptedCounts();
  std::vector<double> held(static_cast<std::size_t>(spec.tasks));
  constexpr int kBatch = 256;
  for (int begin = 0; begin < spec.tasks; begin += kBatch) {
    const int end = std::min(spec.tasks, begin + kBatch);
    std::vector<Samples> sets;
    for (int t = begin; t < end; ++t)
      sets.push_back(
          visibleSet(spec, pools[static_cast<std::size_t>(t) % pools.size()], t, a, lo, hi));
    std::vector<const Samples*> ptrs;
    for (const Samples& s : sets)
      ptrs.push_back(&s);
    const std::vector<ConvexPolygon> spaces =
        model.generate(ptrs, std::vector<double>(ptrs.size(), alpha));
    for (std::size_t k = 0; k < spaces.size(); ++k)
      held[static_cast<std::size_t>(begin) + k] = spaces[k].coverage(sets[k].points());
  }
  return held;
}

}  // namespace

FitRecord measureFit(const NnModel& model, const FitSpec& spec, const ProgressFn& progress) {
  if (spec.tasks < 1000 || spec.tasks > 10000000)
    throw InvalidInput("qualify: tasks per alpha must be in [1000, 10000000] (a 0.1% quantile)");
  if (spec.instances < 1 || spec.pool < 200 || spec.samples < Samples::kMinCount)
    throw InvalidInput("qualify: instances >= 1, pool >= 200 and samples >= 10 are needed");
  const FamilyPtr family = makeFamily(model.family());
  const bool paper = model.protocol() == "paper";
  const int ninst = paper ? 1 : spec.instances;
  const auto [lo, hi] = model.acceptedCounts();
  if ((hi > 0 ? hi : spec.samples) > spec.pool)
    throw InvalidInput("qualify: the pool must hold the largest visible set");
  if (progress)
    progress("qualify: drawing " + std::to_string(ninst) + " " + model.family() + " instance(s)");
  std::vector<PointMatrix> pools(static_cast<std::size_t>(ninst));
  parallelFor(ninst, resolveThreads(spec.threads), [&](int k) {
    const std::uint64_t s =
        paper ? spec.instance_seed
              : streamSeed("qualify/instance", spec.seed, static_cast<std::uint64_t>(k));
    Rng rng(streamSeed("qualify/pool", s, spec.seed));
    pools[static_cast<std::size_t>(k)] = family->instance(s)->sample(spec.pool, rng);
  });
  FitRecord fit;
  fit.alphas = model.alphas();
  fit.tasks = spec.tasks;
  for (std::size_t a = 0; a < fit.alphas.size(); ++a) {
    std::vector<double> held = heldCoverage(model, spec, pools, a, fit.alphas[a]);
    const auto q = static_cast<std::size_t>(std::floor(0.001 * spec.tasks));
    std::nth_element(held.begin(), held.begin() + static_cast<std::ptrdiff_t>(q), held.end());
    fit.coverage_q001.push_back(held[q]);
    if (progress)
      progress("qualify: alpha " + std::to_string(fit.alphas[a]) +
               ": 0.1% quantile of in-sample coverage " + std::to_string(held[q]));
  }
  return fit;
}

}  // namespace obspace::experiments
