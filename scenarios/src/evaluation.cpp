#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/obstacle_space/jobs.hpp>
#include <obspace/obstacle_space/limits.hpp>
#include <obspace/obstacle_space/oracle.hpp>
#include <obspace/obstacle_space/parallel.hpp>
#include <obspace/scenarios/certify.hpp>
#include <obspace/scenarios/evaluation.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

namespace obspace::scenarios {
namespace {

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct InstanceData {
  InstancePtr instance;
  PointMatrix truth;
  PointMatrix pool;
};

std::uint64_t instanceSeedOf(const EvaluationConfig& c, int k) {
  return c.protocol == Protocol::kPaper ? c.instance_seed : evaluationInstanceSeed(c.seed, k);
}

int instanceCount(const EvaluationConfig& c) {
  return c.protocol == Protocol::kPaper ? 1 : std::min(c.instances, c.tasks);
}

InstanceData prepare(const EvaluationConfig& c, const Family& family, int k,
                     bool calibration = false) {
  const std::uint64_t s =
      !calibration ? instanceSeedOf(c, k)
      : c.protocol == Protocol::kPaper
          ? c.instance_seed
          : streamSeed("evaluate/calibration-instance", c.seed, static_cast<std::uint64_t>(k));
  InstanceData d;
  d.instance = family.instance(s);
  Rng truth_rng(
      streamSeed(calibration ? "evaluate/calibration-truth" : "evaluate/truth", s, c.seed));
  d.truth = d.instance->sample(c.truth, truth_rng);
  Rng pool_rng(streamSeed(calibration ? "evaluate/calibration-pool" : "evaluate/pool", s, c.seed));
  d.pool = d.instance->sample(poolSize(c), pool_rng);
  return d;
}

// The owner group of job (task t = job / na, alpha job % na): the task's instance when there are
// at least as many instances as processes (so each process samples only its instances), else the
// task. Either way by index alone.
JobOwner ownerGroup(int instances, int tasks, int na, const Cluster& cluster) {
  const int used = std::min(instances, tasks);
  if (used >= cluster.size())
    return {[=](int job) { return (job / na) % used; }};
  return {[=](int job) { return job / na; }};
}

// Draws the instances that this process's jobs of `table` use (job = task * na + alpha, task t
// on instance t % data.size()); the others stay empty.
void prepareOwned(std::vector<InstanceData>& data, const EvaluationConfig& c, const Family& family,
                  bool calibration, const JobTable& table, int na, const Cluster& cluster,
                  const Workers& workers) {
  const int n = static_cast<int>(data.size());
  std::vector<int> used;
  std::vector<char> seen(data.size(), 0);
  for (const int job : table.owned(cluster)) {
    const int k = (job / na) % n;
    if (!seen[static_cast<std::size_t>(k)]) {
      seen[static_cast<std::size_t>(k)] = 1;
      used.push_back(k);
    }
  }
  parallelFor(static_cast<int>(used.size()), workers, [&](int i) {
    const int k = used[static_cast<std::size_t>(i)];
    data[static_cast<std::size_t>(k)] = prepare(c, family, k, calibration);
  });
}

// count distinct rows of pool, by a partial Fisher-Yates shuffle of an index array that is undone
// afterwards, so each draw costs O(count) whatever the pool size.
PointMatrix drawVisible(const PointMatrix& pool, Eigen::Index count, Rng& rng,
                        std::vector<Eigen::Index>& index) {
  const Eigen::Index n = pool.rows();
  if (static_cast<Eigen::Index>(index.size()) != n) {
    index.resize(static_cast<std::size_t>(n));
    std::iota(index.begin(), index.end(), Eigen::Index{0});
  }
  PointMatrix out(count, 2);
  std::vector<std::pair<Eigen::Index, Eigen::Index>> swaps;
  swaps.reserve(static_cast<std::size_t>(count));
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Index j = std::uniform_int_distribution<Eigen::Index>(i, n - 1)(rng);
    std::swap(index[i], index[j]);
    swaps.emplace_back(i, j);
    out.row(i) = pool.row(index[i]);
  }
  for (auto it = swaps.rbegin(); it != swaps.rend(); ++it)
    std::swap(index[it->first], index[it->second]);
  return out;
}

Rng visibleRng(const EvaluationConfig& c, int task, std::size_t alpha_index, Eigen::Index count) {
  return Rng(streamSeed("evaluate/visible", c.seed,
                        static_cast<std::uint64_t>(task) * 64 + alpha_index,
                        static_cast<std::uint64_t>(count)));
}

// The calibration instances a configuration uses (family protocol; 1 under the paper protocol).
int calibrationInstances(const EvaluationConfig& c) {
  if (c.protocol == Protocol::kPaper)
    return 1;
  if (c.calibration_instances > 0)
    return c.calibration_instances;
  return c.certify > 0.0 ? defaultCalibration(c.certify_rule, c.certify, c.certify_confidence) : 20;
}

std::vector<GeneratorPtr> makeGenerators(const EvaluationConfig& c) {
  std::vector<GeneratorPtr> out;
  for (const MethodSpec& m : c.methods)
    out.push_back(makeMethod(c.runtime.registry(), m, c.family, protocolName(c.protocol)));
  return out;
}

// A row's coverage statistics over its nt tasks (coverage(t): task t's coverage, a fraction;
// row.alpha set): range, mean absolute and squared error, RMSE and correctness. Returns the
// number of tasks whose coverage exceeds alpha.
template <typename Coverage>
int coverageStats(EvaluationRow& row, int nt, Coverage coverage) {
  row.min_coverage = 1.0;
  row.max_coverage = 0.0;
  double abs_sum = 0.0, sq_sum = 0.0;
  int correct = 0;
  for (int t = 0; t < nt; ++t) {
    const double c = coverage(t), err = c - row.alpha;
    abs_sum += std::abs(err);
    sq_sum += err * err;
    row.min_coverage = std::min(row.min_coverage, c);
    row.max_coverage = std::max(row.max_coverage, c);
    correct += c > row.alpha;
  }
  row.mae_pp = 100.0 * abs_sum / nt;
  row.mse = sq_sum / nt;
  row.rmse_pp = 100.0 * std::sqrt(row.mse);
  row.correctness = static_cast<double>(correct) / nt;
  return correct;
}

// The oracles of one run (EvaluationConfig::oracle), fitted once per (instance, alpha) by the
// first job that needs them: area and truth coverage of the single- and the multi-part oracle,
// the fitting time [ms] and the KDE's alpha region's hull area over the single-part oracle's.
class OracleCache {
 public:
  using Values = std::array<double, 6>;
  OracleCache(int instances, std::size_t alphas)
      : alphas_(alphas),
        once_(std::make_unique<std::once_flag[]>(static_cast<std::size_t>(instances) * alphas)),
        values_(static_cast<std::size_t>(instances) * alphas) {}
  const Values& get(const InstanceData& d, int instance, std::size_t a, double alpha) {
    const std::size_t i = static_cast<std::size_t>(instance) * alphas_ + a;
    std::call_once(once_[i], [&] {
      const auto t0 = std::chrono::steady_clock::now();
      const OracleRegions o = oracleRegions(Samples(d.truth), alpha);
      values_[i] = {o.single.space.area(), o.single.space.coverage(d.truth),
                    o.multi.space.area(),  o.multi.space.coverage(d.truth),
                    1e3 * seconds(t0),     o.single.hdr_hull_area / o.single.space.area()};
    });
    return values_[i];
  }

 private:
  std::size_t alphas_;
  std::unique_ptr<std::once_flag[]> once_;
  std::vector<Values> values_;
};

// Mean and median of v (NaN when empty).
std::pair<double, double> meanMedian(std::vector<double> v) {
  if (v.empty())
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return {mean, v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h])};
}

// The oracle part of a result: every row's area ratios to the oracles (oracle[a * nt + t]: task
// t's instance's values at alpha a), then the rows "oracle" and "multi-oracle".
void addOracleRows(EvaluationResult& result, const EvaluationConfig& c,
                   const std::vector<OracleCache::Values>& oracle,
                   const std::function<double(std::size_t, std::size_t, int)>& area) {
  const std::size_t na = c.alphas.size();
  const int nt = c.tasks;
  for (std::size_t k = 0; k < result.rows.size(); ++k) {
    EvaluationRow& row = result.rows[k];
    std::vector<double> one, multi;
    for (int t = 0; t < nt; ++t) {
      const OracleCache::Values& o = oracle[(k % na) * static_cast<std::size_t>(nt) + t];
      one.push_back(area(k / na, k % na, t) / o[0]);
      multi.push_back(area(k / na, k % na, t) / o[2]);
    }
    std::tie(row.oracle_ratio_mean, row.oracle_ratio_median) = meanMedian(one);
    std::tie(row.multi_oracle_ratio_mean, row.multi_oracle_ratio_median) = meanMedian(multi);
  }
  for (const bool multi_part : {false, true}) {
    for (std::size_t a = 0; a < na; ++a) {
      EvaluationRow row;
      row.identity = oracleIdentity(multi_part);
      row.method = row.identity.method();
      row.samples = c.truth;
      row.alpha = c.alphas[a];
      row.tasks = nt;
      row.reference = true;
      const auto task = [&](int t) -> const OracleCache::Values& {
        return oracle[a * static_cast<std::size_t>(nt) + static_cast<std::size_t>(t)];
      };
      coverageStats(row, nt, [&](int t) { return task(t)[multi_part ? 3 : 1]; });
      double area_sum = 0.0, ms = 0.0, inflation = 0.0;
      std::vector<double> one, multi;
      for (int t = 0; t < nt; ++t) {
        const OracleCache::Values& o = task(t);
        const double area = o[multi_part ? 2 : 0];
        area_sum += area;
        ms += o[4];
        inflation += o[5];
        one.push_back(area / o[0]);
        multi.push_back(area / o[2]);
      }
      row.mean_area = area_sum / nt;
      row.mean_ms = ms / nt;  // both oracles of the task's instance and alpha, fitted once
      row.kde_inflation = inflation / nt;
      std::tie(row.oracle_ratio_mean, row.oracle_ratio_median) = meanMedian(one);
      std::tie(row.multi_oracle_ratio_mean, row.multi_oracle_ratio_median) = meanMedian(multi);
      result.rows.push_back(row);
    }
  }
}

// The Gaussian references of a certified run with oracles, per sample count and alpha, at the
// run's certification settings (seeds "evaluate/gaussian-reference" (seed, count, alpha index)).
std::vector<GaussianReference> gaussianReferences(const EvaluationConfig& c,
                                                  const std::set<Eigen::Index>& counts) {
  const int k = c.protocol == Protocol::kFamily ? calibrationInstances(c) : c.calibration_tasks;
  std::vector<GaussianReference> out;
  for (const Eigen::Index n : counts) {
    for (std::size_t a = 0; a < c.alphas.size(); ++a) {
      out.push_back(gaussianReference(
          n, c.alphas[a], c.certify, c.certify_rule, c.certify_confidence, k, c.truth, 20,
          streamSeed("evaluate/gaussian-reference", c.seed, static_cast<std::uint64_t>(n), a)));
    }
  }
  return out;
}

// The largest KDE grid among the generators (0 without one), for memory estimates.
double largestGrid(const std::vector<GeneratorPtr>& generators) {
  double grid = 0.0;
  for (const GeneratorPtr& g : generators) {
    const Identity id = g->identity();
    for (const char* key : {"grid", "base.grid"}) {
      if (const std::string v = id.value(key); !v.empty())
        grid = std::max(grid, std::stod(v));
    }
  }
  return grid;
}

// Task t runs on instance t % instances: the mean of the per-instance rates +- 1.96 standard
// errors over instances.
Interval clusteredInterval(int tasks, int instances, const std::function<bool(int)>& correct) {
  const int used = std::min(tasks, instances);
  std::vector<double> hits(static_cast<std::size_t>(used), 0.0), count(hits.size(), 0.0);
  for (int t = 0; t < tasks; ++t) {
    hits[static_cast<std::size_t>(t % used)] += correct(t) ? 1.0 : 0.0;
    count[static_cast<std::size_t>(t % used)] += 1.0;
  }
  double mean = 0.0;
  for (std::size_t i = 0; i < hits.size(); ++i)
    mean += hits[i] / count[i] / used;
  if (used < 2)
    return {};
  double var = 0.0;
  for (std::size_t i = 0; i < hits.size(); ++i)
    var += std::pow(hits[i] / count[i] - mean, 2) / (used - 1);
  const double half = 1.959963984540054 * std::sqrt(var / used);
  return {std::max(0.0, mean - half), std::min(1.0, mean + half)};
}

}  // namespace

GeneratorPtr makeMethod(const GeneratorRegistry& registry, const MethodSpec& method,
                        const std::string& family, const std::string& protocol) {
  MethodOptions o = method.options;
  o.context.emplace("family", family);
  o.context.emplace("protocol", protocol);
  return registry.make(method.method, o);
}

std::vector<MethodSpec> parseMethodList(std::string_view list, const GeneratorRegistry& registry) {
  std::vector<MethodSpec> out;
  std::stringstream ss{std::string(list)};
  for (std::string item; std::getline(ss, item, ',');) {
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == item.size()) {
      throw InvalidInput("method entry '" + item + "' is not METHOD:SAMPLES (e.g. bb:100)");
    }
    MethodSpec m;
    m.method = item.substr(0, colon);
    const std::string count = item.substr(colon + 1);
    std::size_t used = 0;
    long long n = 0;
    try {
      n = std::stoll(count, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != count.size()) {
      throw InvalidInput("sample count '" + count + "' in '" + item + "' is not an integer");
    }
    if (n < Samples::kMinCount) {
      throw InvalidInput("sample count in '" + item + "' is below the minimum of " +
                         std::to_string(Samples::kMinCount));
    }
    m.samples = static_cast<Eigen::Index>(n);
    registry.description(m.method);  // unknown names fail here
    out.push_back(m);
  }
  if (out.empty())
    throw InvalidInput("the method list is empty");
  return out;
}

std::string protocolName(Protocol protocol) {
  return protocol == Protocol::kPaper ? "paper" : "family";
}

Protocol parseProtocol(std::string_view name) {
  if (name == "paper")
    return Protocol::kPaper;
  if (name == "family")
    return Protocol::kFamily;
  throw InvalidInput("unknown protocol '" + std::string(name) + "' (known: paper, family)");
}

Eigen::Index poolSize(const EvaluationConfig& c) {
  if (c.pool > 0)
    return c.pool;
  Eigen::Index largest = 0;
  for (const MethodSpec& m : c.methods)
    largest = std::max(largest, m.samples);
  const Eigen::Index base = c.protocol == Protocol::kPaper ? 200000 : 40000;
  return std::max(base, 4 * largest);
}

std::uint64_t evaluationInstanceSeed(std::uint64_t seed, int k) {
  return streamSeed("evaluate/instance", seed, static_cast<std::uint64_t>(k));
}

namespace {

// Task counts are ints and jobs are tasks x alphas: bounded well inside int.
constexpr int kMaxTasks = 10000000;

// Bytes an evaluation holds at its peak: every instance's truth and pool (evaluated and
// calibration instances), one result cell per method, alpha and task, and a KDE grid with its
// zero-padded FFT buffers per thread. Doubles: the counts may be absurd.
double memoryEstimate(const EvaluationConfig& c, double grid_size) {
  const double per_instance =
      16.0 * (static_cast<double>(c.truth) + static_cast<double>(poolSize(c)));
  const double instances =
      static_cast<double>(instanceCount(c)) +
      (c.calibrate > 0.0 || c.certify > 0.0 ? std::max(calibrationInstances(c), 1) : 0);
  const double cells = 24.0 * static_cast<double>(c.methods.size()) *
                       static_cast<double>(c.alphas.size()) *
                       (static_cast<double>(c.tasks) + std::max(c.calibration_tasks, 0));
  const double grid = 2.0 * grid_size;
  return instances * per_instance + cells + resolveThreads(c.threads) * 48.0 * grid * grid;
}

// A given certificate must be for the family protocol, the family, one of the evaluated
// generators and its sample count, and every evaluated alpha.
void checkCertificateFor(const EvaluationConfig& c, const std::vector<GeneratorPtr>& generators,
                         const std::string& path) {
  const Certificate cert = loadCertificate(path);  // messages name the file
  if (c.protocol != Protocol::kFamily)
    throw InvalidInput(path + ": certificates apply under the family protocol only");
  cert.requireFamily(c.family);
  std::string why = "its method " + cert.label() + " is not evaluated";
  bool matched = false;
  for (std::size_t m = 0; m < c.methods.size() && !matched; ++m) {
    if (generators[m]->identity().method() != cert.method())
      continue;
    try {
      cert.requireFor(generators[m]->identity(), c.methods[m].samples);
      matched = true;
    } catch (const InvalidInput& e) {
      why = e.what();
    }
  }
  if (!matched)
    throw InvalidInput(why.rfind(path, 0) == 0 ? why : path + ": " + why);
  for (double a : c.alphas)
    cert.scaleAt(a);  // throws naming the certified alphas, or that it covers lead times
}

}  // namespace

void validate(const EvaluationConfig& c) {
  makeFamily(c.family);
  if (c.methods.empty())
    throw InvalidInput("no methods to evaluate");
  const std::vector<GeneratorPtr> generators = makeGenerators(c);  // bad options fail here
  for (const MethodSpec& m : c.methods) {
    if (m.samples < Samples::kMinCount) {
      throw InvalidInput(m.label() + ": sample count below the minimum of " +
                         std::to_string(Samples::kMinCount));
    }
    if (m.samples > poolSize(c)) {
      throw InvalidInput(m.label() + ": more samples than the pool of " +
                         std::to_string(poolSize(c)));
    }
  }
  if (c.alphas.empty())
    throw InvalidInput("no alphas to evaluate");
  for (double a : c.alphas)
    requireAlpha(a);
  if (c.tasks < 1 || c.tasks > kMaxTasks)
    throw InvalidInput("tasks must be between 1 and " + std::to_string(kMaxTasks));
  if (c.calibration_tasks < 1 || c.calibration_tasks > kMaxTasks)
    throw InvalidInput("calibration tasks must be between 1 and " + std::to_string(kMaxTasks));
  if (c.calibration_instances < 0)
    throw InvalidInput("calibration instances must be >= 0 (0: the default)");
  for (const std::string& path : c.certificates)
    checkCertificateFor(c, generators, path);
  if (c.truth < 1000)
    throw InvalidInput("truth samples must be at least 1000");
  if (c.protocol == Protocol::kFamily && c.instances < 1) {
    throw InvalidInput("instances must be at least 1");
  }
  if (c.threads < 0)
    throw InvalidInput("threads must be >= 0 (0: all cores)");
  requireMemory(memoryEstimate(c, largestGrid(generators)),
                "this evaluation (tasks, truth, pool, instances, grid)");
  if (c.certify != 0.0) {
    if (c.calibrate > 0.0)
      throw InvalidInput("certify and calibrate exclude each other");
    const int k = c.protocol == Protocol::kFamily ? calibrationInstances(c) : c.calibration_tasks;
    // delta valid and K big enough (the message names the minimum)
    certificateRank(static_cast<std::size_t>(k), c.certify_rule, c.certify, c.certify_confidence);
  }
}

namespace {

// One evaluation under way: its configuration and what every stage shares.
struct Run {
  Run(const EvaluationConfig& config, const ProgressFn& p)
      : c(config),
        family(makeFamily(config.family)),
        workers(config.runtime.workers(resolveThreads(config.threads))),
        cluster(orLocal(config.sharding.cluster)),
        ninst(instanceCount(config)),
        na_jobs(static_cast<int>(config.alphas.size())),
        nm(config.methods.size()),
        na(config.alphas.size()),
        certifying(config.certify > 0.0),
        progress(p),
        start(std::chrono::steady_clock::now()) {}
  void say(const std::string& msg) const {
    if (progress)
      progress(msg);
  }
  // The jobs of `tasks` tasks (job = task * alphas + alpha) on `instances` instances.
  JobTable table(std::string name, int instances, int tasks, std::string unit) const {
    JobTable t;
    t.name = std::move(name);
    t.jobs = tasks * na_jobs;
    t.owner = ownerGroup(instances, tasks, na_jobs, cluster);
    t.unit = std::move(unit);
    return t;
  }

  const EvaluationConfig& c;
  FamilyPtr family;
  Workers workers;
  const Cluster& cluster;
  int ninst, na_jobs;
  std::size_t nm, na;
  bool certifying;
  ProgressFn progress;
  std::chrono::steady_clock::time_point start;
  std::vector<GeneratorPtr> generators;
  std::set<Eigen::Index> counts;  // the methods' sample counts
};

// Per method and alpha (index m * na + a): the scale applied to its spaces, the delta of its
// guarantee and whether it is certified.
struct Scales {
  std::vector<double> scale, delta;
  std::vector<char> certified;
};

// Calibration job (task t = job / na, alpha job % na): each method's needed scale on the task's
// calibration instance (the certified one, or the coverage scale under --calibrate).
std::vector<double> calibrationJob(const Run& run, const std::vector<InstanceData>& cal, int job) {
  const int t = job / run.na_jobs;
  const auto a = static_cast<std::size_t>(job % run.na_jobs);
  const InstanceData& d = cal[static_cast<std::size_t>(t) % cal.size()];
  const double alpha = run.c.alphas[a];
  thread_local std::vector<Eigen::Index> index;
  std::vector<double> out(run.nm);
  for (Eigen::Index count : run.counts) {
    Rng rng(streamSeed("evaluate/calibration-visible", run.c.seed,
                       static_cast<std::uint64_t>(t) * 64 + a, static_cast<std::uint64_t>(count)));
    const Samples visible(drawVisible(d.pool, count, rng, index));
    for (std::size_t m = 0; m < run.nm; ++m) {
      if (run.c.methods[m].samples != count)
        continue;
      const ObstacleSpace poly = run.generators[m]->generateSpace(visible, alpha);
      out[m] = run.certifying ? neededScale(poly, d.truth, alpha)
                              : coverageScale(poly, d.truth, alpha, 0.2, 5.0);
    }
  }
  return out;
}

// The scale of method and alpha k = m * na + a from its calibration tasks' needed scales: the
// certified quantile, or the --calibrate quantile.
double scaleFrom(const Run& run, std::vector<double> need, std::size_t k) {
  const EvaluationConfig& c = run.c;
  if (run.certifying) {
    const double s = certifiedQuantile(need, c.certify_rule, c.certify, c.certify_confidence);
    if (!std::isfinite(s))
      throw InvalidInput("evaluate: " + c.methods[k / run.na].label() +
                         " cannot be certified at alpha " + std::to_string(c.alphas[k % run.na]));
    return s;
  }
  std::sort(need.begin(), need.end());
  const std::size_t q =
      std::min(need.size() - 1, static_cast<std::size_t>(std::ceil(c.calibrate * need.size())) - 1);
  return need[q];
}

// Equal-correctness comparison: per method and alpha, the scale that puts the wanted share of
// calibration tasks above alpha (1 without --calibrate or --certify).
std::vector<double> calibrationScales(const Run& run) {
  const EvaluationConfig& c = run.c;
  std::vector<double> scale(run.nm * run.na, 1.0);
  if (!(c.calibrate > 0.0 || run.certifying))
    return scale;
  const int nc = calibrationInstances(c);
  run.say("evaluate: calibrating every method on " + std::to_string(c.calibration_tasks) +
          " tasks per alpha from " + std::to_string(nc) + " calibration instance(s)");
  // Certifying under the family protocol: one task on each calibration instance.
  const int ct = run.certifying && c.protocol == Protocol::kFamily ? nc : c.calibration_tasks;
  std::vector<InstanceData> cal(static_cast<std::size_t>(nc));
  JobTable table = run.table("evaluate/calibration", nc, ct, "calibration tasks");
  table.everyone = true;  // every process needs every scale
  prepareOwned(cal, c, *run.family, true, table, run.na_jobs, run.cluster, run.workers);
  const std::vector<std::vector<double>> need =
      runJobs<std::vector<double>>(table, run.workers, c.sharding, run.progress,
                                   [&](int job) { return calibrationJob(run, cal, job); });
  for (std::size_t k = 0; k < scale.size(); ++k) {
    std::vector<double> v;
    for (int t = 0; t < ct; ++t)
      v.push_back(need[static_cast<std::size_t>(t * run.na_jobs) + k % run.na].at(k / run.na));
    scale[k] = scaleFrom(run, std::move(v), k);
  }
  return scale;
}

// The calibrated scales, then the given certificates in place of their methods' calibration.
Scales scalesOf(const Run& run) {
  const EvaluationConfig& c = run.c;
  Scales s{calibrationScales(run), std::vector<double>(run.nm * run.na, c.certify),
           std::vector<char>(run.nm * run.na, run.certifying ? 1 : 0)};
  for (const std::string& path : c.certificates) {
    const Certificate cert = loadCertificate(path);
    for (std::size_t m = 0; m < run.nm; ++m) {
      if (c.methods[m].samples != cert.samples ||
          !cert.identity.difference(run.generators[m]->identity()).empty())
        continue;
      for (std::size_t a = 0; a < run.na; ++a) {
        s.scale[m * run.na + a] = cert.scaleAt(c.alphas[a]);
        s.delta[m * run.na + a] = cert.delta;
        s.certified[m * run.na + a] = 1;
      }
      run.say("evaluate: " + c.methods[m].label() + " scaled by the certificate " + path);
    }
  }
  return s;
}

// Task job (task t = job / na, alpha job % na): coverage, area and generation time [ms] of each
// method's scaled space, then (with oracles) the task's oracle values.
std::vector<double> taskJob(const Run& run, const std::vector<InstanceData>& data,
                            const std::vector<double>& scale, OracleCache& oracles, int job) {
  const int t = job / run.na_jobs;
  const auto a = static_cast<std::size_t>(job % run.na_jobs);
  const InstanceData& d = data[static_cast<std::size_t>(t % run.ninst)];
  const double alpha = run.c.alphas[a];
  thread_local std::vector<Eigen::Index> index;
  std::vector<double> out(3 * run.nm);
  if (run.c.oracle) {
    const OracleCache::Values& o = oracles.get(d, t % run.ninst, a, alpha);
    out.insert(out.end(), o.begin(), o.end());
  }
  for (Eigen::Index count : run.counts) {
    Rng rng = visibleRng(run.c, t, a, count);
    const Samples visible(drawVisible(d.pool, count, rng, index));
    for (std::size_t m = 0; m < run.nm; ++m) {
      if (run.c.methods[m].samples != count)
        continue;
      const auto t0 = std::chrono::steady_clock::now();
      ObstacleSpace poly = run.generators[m]->generateSpace(visible, alpha);
      out[3 * m + 2] = 1e3 * seconds(t0);
      if (scale[m * run.na + a] != 1.0)
        poly = poly.scaled(scale[m * run.na + a]);
      out[3 * m] = poly.coverage(d.truth);
      out[3 * m + 1] = poly.area();
    }
  }
  return out;
}

// The records of every task, read back: per method, alpha and task (records[t * na + a]).
class TaskRecords {
 public:
  TaskRecords(const Run& run, std::vector<std::vector<double>> records)
      : na_(run.na), records_(std::move(records)) {}
  double coverage(std::size_t m, std::size_t a, int t) const { return at(t, a).at(3 * m); }
  double area(std::size_t m, std::size_t a, int t) const { return at(t, a).at(3 * m + 1); }
  double ms(std::size_t m, std::size_t a, int t) const { return at(t, a).at(3 * m + 2); }
  // Task t's oracle values at alpha a (nm: the methods before them in the record).
  OracleCache::Values oracle(std::size_t nm, std::size_t a, int t) const {
    OracleCache::Values o;
    std::copy_n(at(t, a).begin() + static_cast<long>(3 * nm), o.size(), o.begin());
    return o;
  }

 private:
  const std::vector<double>& at(int t, std::size_t a) const {
    return records_[static_cast<std::size_t>(t) * na_ + a];
  }
  std::size_t na_;
  std::vector<std::vector<double>> records_;
};

// Method m's row at alpha a over the run's tasks.
EvaluationRow methodRow(const Run& run, const Scales& s, const TaskRecords& r, std::size_t m,
                        std::size_t a) {
  const int nt = run.c.tasks;
  const std::size_t k = m * run.na + a;
  EvaluationRow row;
  row.method = run.c.methods[m].method;
  row.samples = run.c.methods[m].samples;
  row.alpha = run.c.alphas[a];
  row.tasks = nt;
  row.scale = s.scale[k];
  const int correct = coverageStats(row, nt, [&](int t) { return r.coverage(m, a, t); });
  double area = 0.0, ms = 0.0;
  for (int t = 0; t < nt; ++t) {
    area += r.area(m, a, t);
    ms += r.ms(m, a, t);
  }
  const Interval ci = wilson95(static_cast<std::uint64_t>(correct), static_cast<std::uint64_t>(nt));
  row.correctness_lo = ci.lo;
  row.correctness_hi = ci.hi;
  const Interval clustered =
      clusteredInterval(nt, run.ninst, [&](int t) { return r.coverage(m, a, t) > row.alpha; });
  row.correctness_instance_lo = clustered.lo;
  row.correctness_instance_hi = clustered.hi;
  row.certified = s.certified[k] != 0;
  row.delta = s.delta[k];
  row.identity = run.generators[m]->identity();
  // Consistent with the guarantee when the interval reaches 1 - delta (the clustered one when
  // the tasks spread over several instances).
  const double upper = run.ninst >= 2 ? row.correctness_instance_hi : row.correctness_hi;
  row.consistent = !row.certified || upper >= 1.0 - row.delta;
  row.mean_area = area / nt;
  row.mean_ms = ms / nt;
  return row;
}

// Every method's rows, then (with oracles) the oracle rows and the Gaussian references.
void foldRows(const Run& run, const Scales& s, const TaskRecords& r, EvaluationResult& result) {
  for (std::size_t m = 0; m < run.nm; ++m) {
    for (std::size_t a = 0; a < run.na; ++a)
      result.rows.push_back(methodRow(run, s, r, m, a));
  }
  if (!run.c.oracle)
    return;
  const int nt = run.c.tasks;
  std::vector<OracleCache::Values> oracle;
  for (std::size_t a = 0; a < run.na; ++a) {
    for (int t = 0; t < nt; ++t)
      oracle.push_back(r.oracle(run.nm, a, t));
  }
  addOracleRows(result, run.c, oracle,
                [&](std::size_t m, std::size_t a, int t) { return r.area(m, a, t); });
  if (run.certifying)
    result.gaussian_references = gaussianReferences(run.c, run.counts);
}

}  // namespace

EvaluationResult evaluate(const EvaluationConfig& config, const ProgressFn& progress) {
  validate(config);
  Run run(config, progress);
  run.say("evaluate: drawing " + std::to_string(config.truth) + " truth and " +
          std::to_string(poolSize(config)) + " pool samples for the instance(s) of " +
          config.family + " this process's tasks use (of " + std::to_string(run.ninst) + ")");
  const JobTable tasks = run.table("evaluate", run.ninst, config.tasks, "tasks");
  std::vector<InstanceData> data(static_cast<std::size_t>(run.ninst));
  prepareOwned(data, config, *run.family, false, tasks, run.na_jobs, run.cluster, run.workers);
  EvaluationResult result;
  result.sampling_s = seconds(run.start);
  run.say("evaluate: sampling took " + std::to_string(result.sampling_s) + " s");
  run.generators = makeGenerators(config);
  for (const MethodSpec& m : config.methods)
    run.counts.insert(m.samples);

  const Scales scales = scalesOf(run);
  OracleCache oracles(config.oracle ? run.ninst : 0, run.na);
  TaskRecords records(run, runJobs<std::vector<double>>(
                               tasks, run.workers, config.sharding, progress, [&](int job) {
                                 return taskJob(run, data, scales.scale, oracles, job);
                               }));
  result.instances = run.ninst;
  result.calibration_instances =
      config.calibrate > 0.0 || run.certifying ? calibrationInstances(config) : 0;
  if (run.cluster.root())  // process 0 alone has the records and reports
    foldRows(run, scales, records, result);
  result.wall_s = seconds(run.start);
  return result;
}

GaussianReference gaussianReference(Eigen::Index samples, double alpha, double delta,
                                    CertificateRule rule, double confidence, int calibration,
                                    Eigen::Index truth, int repeats, std::uint64_t seed) {
  requireAlpha(alpha);
  if (samples < Samples::kMinCount || calibration < 1 || truth < 1000 || repeats < 1)
    throw InvalidInput("gaussian reference: samples >= " + std::to_string(Samples::kMinCount) +
                       ", calibration >= 1, truth >= 1000 and repeats >= 1 needed");
  certificateRank(static_cast<std::size_t>(calibration), rule, delta, confidence);  // valid
  constexpr int kTests = 200;  // test draws per calibration draw
  const double r2 = -2.0 * std::log1p(-alpha);
  Rng rng(seed);
  std::normal_distribution<double> z;
  auto draw = [&](Eigen::Index n) {
    PointMatrix p(n, 2);
    for (Eigen::Index i = 0; i < n; ++i)
      p(i, 0) = z(rng), p(i, 1) = z(rng);
    return p;
  };
  const PointMatrix standard = draw(truth);  // the truth: a standard normal, shared
  const auto k = static_cast<std::size_t>(std::floor(alpha * static_cast<double>(truth)));
  double certified = 0.0, uncertified = 0.0;
  std::vector<double> gauges(static_cast<std::size_t>(truth));
  for (int r = 0; r < repeats; ++r) {
    // Each calibration draw's needed scale: the one whose ellipse holds just over alpha.
    std::vector<double> need(static_cast<std::size_t>(calibration));
    for (double& s : need) {
      const Samples fit(draw(samples));
      const Point2 mean = fit.mean();
      const Eigen::Matrix2d inv = fit.covariance().inverse();
      for (Eigen::Index i = 0; i < truth; ++i) {
        const Point2 x = standard.row(i).transpose() - mean;
        gauges[static_cast<std::size_t>(i)] = std::sqrt(x.dot(inv * x) / r2);
      }
      std::nth_element(gauges.begin(), gauges.begin() + static_cast<long>(k), gauges.end());
      s = gauges[k];
    }
    const double scale = certifiedQuantile(need, rule, delta, confidence);
    // A test draw's ellipse over the true one (determinant 1): sqrt(det S).
    for (int t = 0; t < kTests; ++t) {
      const double ratio = std::sqrt(Samples(draw(samples)).covariance().determinant());
      uncertified += ratio;
      certified += ratio * scale * scale;
    }
  }
  const double n = static_cast<double>(repeats) * kTests;
  return {samples, alpha, certified / n, uncertified / n, repeats};
}

TaskExample exampleTask(const EvaluationConfig& config, double alpha) {
  validate(config);
  const auto it = std::find(config.alphas.begin(), config.alphas.end(), alpha);
  if (it == config.alphas.end())
    throw InvalidInput("figure alpha is not one of the evaluated alphas");
  const std::size_t a = static_cast<std::size_t>(it - config.alphas.begin());
  const FamilyPtr family = makeFamily(config.family);
  const InstanceData d = prepare(config, *family, 0);
  TaskExample ex;
  ex.instance = d.instance;
  ex.truth = d.truth;
  std::vector<Eigen::Index> index;
  for (const MethodSpec& m : config.methods) {
    Rng rng = visibleRng(config, 0, a, m.samples);
    ex.visible.push_back(drawVisible(d.pool, m.samples, rng, index));
    const Samples visible(ex.visible.back());
    ex.polygons.push_back(
        makeMethod(config.runtime.registry(), m, config.family, protocolName(config.protocol))
            ->generateSpace(visible, alpha));
    ex.coverage.push_back(ex.polygons.back().coverage(d.truth));
  }
  return ex;
}

}  // namespace obspace::scenarios
