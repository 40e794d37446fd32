#include <obspace/experiments/dataset.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/obstacle_space/jobs.hpp>
#include <obspace/obstacle_space/limits.hpp>
#include <obspace/obstacle_space/parallel.hpp>

#include <algorithm>
#include <iterator>
#include <span>
#include <stdexcept>

namespace obspace {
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

}  // namespace

// A dataset instance as the record of its job.
template <>
struct RecordCodec<DatasetInstance> {
  static void write(RecordWriter& w, const DatasetInstance& inst) {
    w.str(inst.description);
    writePoints(w, inst.pool);
    writePoints(w, inst.truth);
    w.u64(inst.labels.size());
    for (const std::vector<Quad>& labels : inst.labels) {
      w.u64(labels.size());
      for (const Quad& q : labels)
        w.f64s(q);
    }
  }
  static DatasetInstance read(RecordReader& r) {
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
};

}  // namespace obspace

namespace obspace::experiments {

using namespace obspace::scenarios;  // families, streams and protocols
namespace {

Eigen::Index orDefault(Eigen::Index v, bool paper, Eigen::Index p, Eigen::Index f) {
  return v > 0 ? v : (paper ? p : f);
}

// The sizes of a dataset, checked: pools, truths and instance counts.
struct DatasetSizes {
  bool paper = false;
  Eigen::Index pool = 0, label_truth = 0, validation_truth = 0;
  int train = 0, validation = 0;
};

DatasetSizes datasetSizes(const DatasetSpec& spec) {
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
  DatasetSizes z;
  z.paper = spec.protocol == Protocol::kPaper;
  if (!z.paper && (spec.instances < 1 || spec.validation_instances < 1)) {
    throw InvalidInput("family datasets need at least one training and one validation instance");
  }
  z.pool = orDefault(spec.pool, z.paper, 200000, 2000);
  z.label_truth = orDefault(spec.label_truth, z.paper, 50000, 10000);
  z.validation_truth = orDefault(spec.validation_truth, z.paper, 50000, 20000);
  if (z.pool < 1 || z.label_truth < 1 || z.validation_truth < 1)
    throw InvalidInput("dataset pool and truth sizes must be >= 1");
  z.train = z.paper ? 1 : spec.instances;
  z.validation = z.paper ? 1 : spec.validation_instances;
  // The dataset in memory: every instance's pool and truth, and the labels (8 doubles each).
  const double points =
      static_cast<double>(z.train) * static_cast<double>(z.pool + z.label_truth) +
      static_cast<double>(z.validation) * static_cast<double>(z.pool + z.validation_truth);
  const double labels = static_cast<double>(z.train) * static_cast<double>(spec.alphas.size()) *
                        static_cast<double>(spec.labels);
  requireMemory(16.0 * points + 64.0 * labels, "this dataset (instances, pool, truth, labels)");
  return z;
}

// Per alpha, the `labels` smallest of the expert's spaces tuned in the label frames on the truth.
std::vector<std::vector<Quad>> expertLabels(const DatasetSpec& spec, const ExpertGenerator& expert,
                                            const Samples& truth) {
  const std::vector<Frame> frames =
      frameFamily(Frame::principalAxes(truth).theta(), spec.label_frames);
  std::vector<std::vector<Quad>> out;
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
    out.push_back(std::move(labels));
  }
  return out;
}

// Job j: training instance j (labelled) for j < train, else validation instance j - train
// (truth only). Under the paper protocol both are the one instance, drawn from other streams.
DatasetInstance datasetJob(const DatasetSpec& spec, const DatasetSizes& z, const Family& family,
                           const ExpertGenerator& expert, int j) {
  const bool train = j < z.train;
  const int k = train ? j : j - z.train;
  const std::uint64_t s =
      z.paper ? spec.instance_seed
              : (train ? trainingInstanceSeed(spec.seed, k) : validationInstanceSeed(spec.seed, k));
  const InstancePtr inst = family.instance(s);
  Rng pool_rng(streamSeed(train ? "train/pool" : "train/validation-pool", s, spec.seed));
  DatasetInstance out;
  out.description = inst->describe();
  out.pool = inst->sample(z.pool, pool_rng);
  if (train && spec.labels > 0) {
    Rng truth_rng(streamSeed("train/truth", s, spec.seed));
    out.labels = expertLabels(spec, expert, Samples(inst->sample(z.label_truth, truth_rng)));
  } else if (!train) {
    Rng truth_rng(streamSeed("train/validation-truth", s, spec.seed));
    out.truth = inst->sample(z.validation_truth, truth_rng);
  }
  return out;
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
  const DatasetSizes z = datasetSizes(spec);
  ExpertOptions expert_options = spec.expert;
  expert_options.frames = 1;  // tune() is called per frame
  const ExpertGenerator expert(expert_options);

  Dataset d;
  d.family = spec.family;
  d.protocol = z.paper ? "paper" : "family";
  d.seed = spec.seed;
  d.instance_seed = z.paper ? spec.instance_seed : 0;
  d.alphas = spec.alphas;
  JobTable table;
  table.name = "dataset";
  table.jobs = z.train + z.validation;
  table.unit = "instances";
  std::vector<DatasetInstance> records =
      runJobs<DatasetInstance>(table, resolveThreads(spec.threads), spec.sharding, progress,
                               [&](int j) { return datasetJob(spec, z, *family, expert, j); });
  if (records.empty())  // not process 0: it alone holds the dataset
    return d;
  const auto split = records.begin() + z.train;
  d.train.assign(std::make_move_iterator(records.begin()), std::make_move_iterator(split));
  d.validation.assign(std::make_move_iterator(split), std::make_move_iterator(records.end()));
  return d;
}

}  // namespace obspace::experiments
