#include <obspace/experiments/dataset.hpp>
#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/obstacle_space/limits.hpp>
#include <obspace/obstacle_space/parallel.hpp>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <span>
#include <stdexcept>

namespace obspace::experiments {

using namespace obspace::scenarios;  // families, streams and protocols
namespace {

void writePoints(RecordWriter& w, const PointMatrix& m) {
  w.u64(static_cast<std::uint64_t>(m.rows()));
  w.f64s(std::span<const double>(m.data(), static_cast<std::size_t>(m.size())));
}

PointMatrix readPoints(RecordReader& r) {
  const auto rows = static_cast<Eigen::Index>(r.u64());
  const std::vector<double> v = r.f64s();
  if (static_cast<Eigen::Index>(v.size()) != 2 * rows)
    throw std::runtime_error("dataset record: a point block of the wrong size");
  PointMatrix m(rows, 2);
  std::copy(v.begin(), v.end(), m.data());
  return m;
}

// One instance as the record a sharded dataset job returns.
std::string instanceRecord(const DatasetInstance& inst) {
  RecordWriter w;
  w.str(inst.description);
  writePoints(w, inst.pool);
  writePoints(w, inst.truth);
  w.u64(inst.labels.size());
  for (const std::vector<Quad>& labels : inst.labels) {
    w.u64(labels.size());
    for (const Quad& q : labels)
      w.f64s(q);
  }
  return w.take();
}

DatasetInstance instanceFromRecord(const std::string& bytes) {
  RecordReader r(bytes);
  DatasetInstance inst;
  inst.description = r.str();
  inst.pool = readPoints(r);
  inst.truth = readPoints(r);
  inst.labels.resize(r.u64());
  for (std::vector<Quad>& labels : inst.labels) {
    labels.resize(r.u64());
    for (Quad& q : labels) {
      const std::vector<double> v = r.f64s();
      if (v.size() != q.size())
        throw std::runtime_error("dataset record: a label of the wrong size");
      std::copy(v.begin(), v.end(), q.begin());
    }
  }
  return inst;
}

Eigen::Index orDefault(Eigen::Index v, bool paper, Eigen::Index p, Eigen::Index f) {
  return v > 0 ? v : (paper ? p : f);
}

}  // namespace

std::uint64_t trainingInstanceSeed(std::uint64_t seed, int k) {
  return streamSeed("train/instance", seed, static_cast<std::uint64_t>(k));
}

std::uint64_t validationInstanceSeed(std::uint64_t seed, int k) {
  return streamSeed("train/validation-instance", seed, static_cast<std::uint64_t>(k));
}

Dataset buildDataset(const DatasetSpec& spec, const ProgressFn& progress) {
  const FamilyPtr family = makeFamily(spec.family);
  for (double a : spec.alphas)
    requireAlpha(a);
  if (spec.alphas.empty())
    throw InvalidInput("dataset needs at least one alpha");
  if (!std::is_sorted(spec.alphas.begin(), spec.alphas.end()) ||
      std::adjacent_find(spec.alphas.begin(), spec.alphas.end()) != spec.alphas.end()) {
    throw InvalidInput("dataset alphas must be given in increasing order, each once");
  }
  if (spec.labels < 0 || (spec.labels > 0 && spec.label_frames < spec.labels)) {
    throw InvalidInput("dataset needs 0 <= labels <= label frames (0: no expert labels)");
  }
  const bool paper = spec.protocol == Protocol::kPaper;
  if (!paper && (spec.instances < 1 || spec.validation_instances < 1)) {
    throw InvalidInput("family datasets need at least one training and one validation instance");
  }
  const Eigen::Index pool = orDefault(spec.pool, paper, 200000, 2000);
  const Eigen::Index label_truth = orDefault(spec.label_truth, paper, 50000, 10000);
  const Eigen::Index validation_truth = orDefault(spec.validation_truth, paper, 50000, 20000);
  if (pool < 1 || label_truth < 1 || validation_truth < 1)
    throw InvalidInput("dataset pool and truth sizes must be >= 1");
  const int ntrain = paper ? 1 : spec.instances;
  const int nval = paper ? 1 : spec.validation_instances;
  // The dataset in memory: every instance's pool and truth, and the labels (8 doubles each).
  const double points = static_cast<double>(ntrain) * static_cast<double>(pool + label_truth) +
                        static_cast<double>(nval) * static_cast<double>(pool + validation_truth);
  const double labels = static_cast<double>(ntrain) * static_cast<double>(spec.alphas.size()) *
                        static_cast<double>(spec.labels);
  requireMemory(16.0 * points + 64.0 * labels, "this dataset (instances, pool, truth, labels)");
  ExpertOptions expert_options = spec.expert;
  expert_options.frames = 1;  // tune() is called per frame
  const ExpertGenerator expert(expert_options);

  Dataset d;
  d.family = spec.family;
  d.protocol = paper ? "paper" : "family";
  d.seed = spec.seed;
  d.instance_seed = paper ? spec.instance_seed : 0;
  d.alphas = spec.alphas;

  // Jobs: training instances (labelled), then validation instances (truth only). Under the
  // paper protocol both are the one instance, drawn from different streams.
  d.train.resize(static_cast<std::size_t>(ntrain));
  d.validation.resize(static_cast<std::size_t>(nval));
  std::atomic<int> done{0};
  std::mutex mutex;
  const int jobs = ntrain + nval;
  const std::vector<std::string> records = runSharded(
      jobs, resolveThreads(spec.threads),
      [&](int j) {
        const bool train = j < ntrain;
        const int k = train ? j : j - ntrain;
        const std::uint64_t s = paper ? spec.instance_seed
                                      : (train ? trainingInstanceSeed(spec.seed, k)
                                               : validationInstanceSeed(spec.seed, k));
        const InstancePtr inst = family->instance(s);
        const char* tag = train ? "train/pool" : "train/validation-pool";
        Rng pool_rng(streamSeed(tag, s, spec.seed));
        DatasetInstance out;
        out.description = inst->describe();
        out.pool = inst->sample(pool, pool_rng);
        if (train && spec.labels > 0) {
          Rng truth_rng(streamSeed("train/truth", s, spec.seed));
          const Samples truth(inst->sample(label_truth, truth_rng));
          const std::vector<Frame> frames =
              frameFamily(Frame::principalAxes(truth).theta(), spec.label_frames);
          for (double alpha : spec.alphas) {
            std::vector<ExpertSpace> tuned;
            for (const Frame& f : frames)
              tuned.push_back(expert.tune(truth, alpha, f));
            std::stable_sort(tuned.begin(), tuned.end(), [](const auto& a, const auto& b) {
              return a.polygon.area() < b.polygon.area();
            });
            std::vector<Quad> labels;
            for (int l = 0; l < spec.labels; ++l)
              labels.push_back(canonicalQuad(tuned[l].polygon));
            out.labels.push_back(std::move(labels));
          }
        } else if (!train) {
          Rng truth_rng(streamSeed("train/validation-truth", s, spec.seed));
          out.truth = inst->sample(validation_truth, truth_rng);
        }
        const int finished = ++done;
        if (progress && (finished % std::max(1, jobs / 20) == 0)) {
          const std::lock_guard<std::mutex> lock(mutex);
          progress("dataset: " + std::to_string(finished) + " instances of " +
                   std::to_string(jobs) + " done here");
        }
        return instanceRecord(out);
      },
      spec.sharding, "dataset " + spec.sharding.key);
  if (records.empty()) {  // not process 0: it alone holds the dataset
    d.train.clear();
    d.validation.clear();
    return d;
  }
  for (int j = 0; j < jobs; ++j) {
    const bool train = j < ntrain;
    const auto k = static_cast<std::size_t>(train ? j : j - ntrain);
    (train ? d.train : d.validation)[k] = instanceFromRecord(records[static_cast<std::size_t>(j)]);
  }
  return d;
}

}  // namespace obspace::experiments
