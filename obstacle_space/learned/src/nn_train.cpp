// Multi-label training of the learned generator (paper Sec. "Multi-label learning and loss
// function"), validation on held-out tasks, calibration, checkpoints.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/jobs.hpp>
#include <obspace/obstacle_space/limits.hpp>

#include "container.hpp"
#include "nn_internal.hpp"

namespace obspace {
namespace {

constexpr char kCheckpointMagic[8] = {'O', 'B', 'S', 'P', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kCheckpointVersion = 1;

// count distinct indices in [0, n): draw, sort, redraw duplicates (count << n).
std::vector<Eigen::Index> distinctIndices(Eigen::Index n, int count, std::mt19937_64& rng) {
  std::uniform_int_distribution<Eigen::Index> pick(0, n - 1);
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(count));
  for (auto& i : idx)
    i = pick(rng);
  for (;;) {
    std::vector<Eigen::Index> sorted = idx;
    std::sort(sorted.begin(), sorted.end());
    const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
    if (dup == sorted.end())
      return idx;
    *std::find(idx.begin(), idx.end(), *dup) = pick(rng);
  }
}

// The first `count` entries of a random permutation of [0, n) (partial Fisher-Yates).
std::vector<Eigen::Index> shuffledPrefix(Eigen::Index n, Eigen::Index count, std::mt19937_64& rng) {
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i)
    idx[static_cast<std::size_t>(i)] = i;
  for (Eigen::Index i = 0; i < count; ++i) {
    std::uniform_int_distribution<Eigen::Index> pick(i, n - 1);
    std::swap(idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(pick(rng))]);
  }
  idx.resize(static_cast<std::size_t>(count));
  return idx;
}

struct Task {
  std::size_t instance, alpha;
  Samples visible;
};

// Held-out tasks: per alpha, `per_alpha` visible sets from the validation instances.
std::vector<Task> validationTasks(const Dataset& d, int per_alpha, int visible,
                                  std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x76616c6964ULL);
  std::vector<Task> tasks;
  for (std::size_t a = 0; a < d.alphas.size(); ++a) {
    for (int t = 0; t < per_alpha; ++t) {
      const std::size_t i = static_cast<std::size_t>(t) % d.validation.size();
      const PointMatrix& pool = d.validation[i].pool;
      tasks.push_back(
          {i, a, Samples(pool(distinctIndices(pool.rows(), visible, rng), Eigen::all))});
    }
  }
  return tasks;
}

// How a validation runs: its workers and processes (every process gets every task's score), and
// for the final one the calibration margin in binomial standard errors (NaN: no calibration).
struct ValidationJobs {
  Workers workers;
  Sharding sharding;
  double margin_sigmas = std::numeric_limits<double>::quiet_NaN();
};

ValidationJobs validationJobs(const TrainConfig& cfg, bool calibrating) {
  ValidationJobs v;
  v.workers = resolveThreads(cfg.threads);
  v.sharding.cluster = cfg.cluster;
  if (calibrating)
    v.margin_sigmas = cfg.calibration_margin_sigmas;
  return v;
}

struct Validation {
  double mae_pp = 0.0, correctness = 0.0;
  // [alpha][task of that alpha] the scale about the centroid that puts the uncalibrated space
  // above alpha + margin on its validation truth (empty without calibration).
  std::vector<std::vector<double>> need;
};

// The model's spaces for every task in one batch, then a job per task: its coverage of the
// instance's validation truth and (calibrating) its needed scale, by bisection. The margin,
// `sigmas` binomial standard errors of a coverage measured on the validation truth, keeps a
// near-constant output from landing a hair under alpha on other truth samples.
Validation validate(const NnModel& model, const Dataset& d, const std::vector<Task>& tasks,
                    const ValidationJobs& jobs) {
  std::vector<const Samples*> sets;
  std::vector<double> alphas;
  for (const Task& t : tasks) {
    sets.push_back(&t.visible);
    alphas.push_back(d.alphas[t.alpha]);
  }
  const std::vector<ConvexPolygon> polys = model.generate(sets, alphas, false);
  const bool calibrating = !std::isnan(jobs.margin_sigmas);
  JobTable table;
  table.name = "train/validation";
  table.jobs = static_cast<int>(tasks.size());
  table.everyone = true;
  table.reports = 0;
  const std::vector<std::vector<double>> scores =
      runJobs<std::vector<double>>(table, jobs.workers, jobs.sharding, {}, [&](int k) {
        const auto i = static_cast<std::size_t>(k);
        const PointMatrix& truth = d.validation[tasks[i].instance].truth;
        std::vector<double> out{polys[i].coverage(truth)};
        if (calibrating) {
          const double a = alphas[i], n = static_cast<double>(truth.rows());
          out.push_back(coverageScale(polys[i], truth,
                                      a + jobs.margin_sigmas * std::sqrt(a * (1.0 - a) / n)));
        }
        return out;
      });
  Validation v;
  v.need.resize(calibrating ? d.alphas.size() : 0);
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    v.mae_pp += 100.0 * std::abs(scores[k].at(0) - alphas[k]);
    v.correctness += scores[k].at(0) > alphas[k];
    if (calibrating)
      v.need[tasks[k].alpha].push_back(scores[k].at(1));
  }
  v.mae_pp /= static_cast<double>(tasks.size());
  v.correctness /= static_cast<double>(tasks.size());
  return v;
}

// Per alpha, the quantile of the validation tasks' needed scales that puts the wanted share of
// them above alpha + margin.
std::vector<double> calibrate(const Validation& v, double correctness) {
  std::vector<double> scales;
  for (std::vector<double> need : v.need) {
    std::sort(need.begin(), need.end());
    const std::size_t q = std::min(
        need.size() - 1, static_cast<std::size_t>(std::ceil(correctness * need.size())) - 1);
    scales.push_back(need[q]);
  }
  return scales;
}

std::string archiveBytes(const std::function<void(torch::serialize::OutputArchive&)>& fill) {
  torch::serialize::OutputArchive archive;
  fill(archive);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void fromBytes(const std::string& bytes,
               const std::function<void(torch::serialize::InputArchive&)>& use) {
  std::istringstream in(bytes);
  torch::serialize::InputArchive archive;
  archive.load_from(in);
  use(archive);
}

// The expert labels of one example as targets in the set's normalised coordinates. Min-max
// frames keep the canonical order (a positive diagonal map); whitening frames rotate and may
// reflect, so each label is put back in canonical order there.
void writeTargets(const std::vector<Quad>& labels, const std::vector<std::size_t>& order,
                  int targets, const detail::SetFrame& f, bool whiten, float*& out) {
  for (int t = 0; t < targets; ++t) {
    const Quad& q = labels[order[static_cast<std::size_t>(t) % order.size()]];
    if (!whiten) {
      const Point2 lo = f.origin, span = f.A.diagonal();
      for (int k = 0; k < 4; ++k) {
        *out++ = static_cast<float>((q[2 * k] - lo.x()) / span.x());
        *out++ = static_cast<float>((q[2 * k + 1] - lo.y()) / span.y());
      }
      continue;
    }
    std::vector<Point2> v;
    for (int k = 0; k < 4; ++k)
      v.push_back(f.toLocal(Point2(q[2 * k], q[2 * k + 1])));
    if (f.A.determinant() < 0.0)
      std::reverse(v.begin(), v.end());
    for (double x : canonicalQuad(ConvexPolygon(v)))
      *out++ = static_cast<float>(x);
  }
}

// The coverage loss of a batch of one alpha (support output, whitened coordinates). The space
// is {y : u_k . y <= h_k}, h_k = u_k . c + rho_k; its vertices are where consecutive lines meet
// (a negative edge length means a redundant half-plane: penalised, so the vertices are exact).
// Each example's needed scale q is the alpha quantile of its held-out samples' gauge about the
// polygon's centroid g, max_k u_k . (x - g) / (h_k - u_k . g), i.e. the scale about the centroid
// at which the space holds alpha of them, the quantity a certificate ranks. The loss is
// mean log A + 2 (mean log q + z sd log q): the log of the area after a certificate that scales
// to the z-quantile of q over obstacles. A small (log q)^2 pins the free overall scale near 1.
struct CoverageTerms {
  torch::Tensor log_area, log_q, edge;  // per example (B)
};

CoverageTerms coverageTerms(const torch::Tensor& out, const torch::Tensor& truth, double alpha,
                            const NnConfig& c) {
  const int k = c.directions;
  const double step = 2.0 * std::numbers::pi / k;
  const torch::Tensor th = torch::arange(k, torch::kFloat) * step;
  const torch::Tensor cs = torch::cos(th), sn = torch::sin(th);
  const torch::Tensor dirs = torch::stack({cs, sn}, 1);  // (K, 2)
  const torch::Tensor centre = out.slice(1, 0, 2);       // (B, 2)
  const torch::Tensor rho =
      (std::log(detail::gaussRadius(alpha)) + out.slice(1, 2, 2 + k).clamp(-10.0, 10.0)).exp();
  const torch::Tensor h = torch::matmul(centre, dirs.t()) + rho;  // (B, K)
  // Vertex between lines k and k + 1.
  const torch::Tensor h1 = h.roll(-1, 1), cs1 = cs.roll(-1), sn1 = sn.roll(-1);
  const torch::Tensor vx = (h * sn1 - h1 * sn) / std::sin(step);
  const torch::Tensor vy = (h1 * cs - h * cs1) / std::sin(step);
  const torch::Tensor edge = (rho.roll(1, 1) + rho.roll(-1, 1) - 2.0 * std::cos(step) * rho) /
                             std::sin(step);  // edge length on line k
  // Shoelace area and centroid of the vertex ring.
  const torch::Tensor vx1 = vx.roll(-1, 1), vy1 = vy.roll(-1, 1);
  const torch::Tensor cross = vx * vy1 - vx1 * vy;
  const torch::Tensor area = (0.5 * cross.sum(1)).clamp_min(1e-9);  // (B)
  const torch::Tensor gx = ((vx + vx1) * cross).sum(1) / (6.0 * area);
  const torch::Tensor gy = ((vy + vy1) * cross).sum(1) / (6.0 * area);
  const torch::Tensor g = torch::stack({gx, gy}, 1);                             // (B, 2)
  const torch::Tensor slack = (h - torch::matmul(g, dirs.t())).clamp_min(1e-6);  // (B, K)
  const torch::Tensor proj = torch::matmul(truth - g.unsqueeze(1), dirs.t());    // (B, M, K)
  const torch::Tensor gauge = std::get<0>((proj / slack.unsqueeze(1)).max(2));   // (B, M)
  const auto m = truth.size(1);
  const long at = std::clamp<long>(static_cast<long>(std::ceil(alpha * m)) - 1, 2, m - 3);
  const torch::Tensor sorted = std::get<0>(gauge.sort(1));
  const torch::Tensor q = sorted.slice(1, at - 2, at + 3).mean(1).clamp_min(1e-6);  // (B)
  return {area.log(), q.log(), (torch::relu(-edge) / rho).sum(1)};
}

// The loss of a whole batch on one process.
torch::Tensor coverageLoss(const CoverageTerms& t, double z) {
  return t.log_area.mean() + 2.0 * (t.log_q.mean() + z * t.log_q.std()) +
         0.1 * t.log_q.pow(2).mean() + 10.0 * t.edge.mean();
}

// A process's share of the loss of a batch of `batch` examples split over processes: its
// gradient, summed over the processes, is the whole batch's. The spread term's gradient comes
// from the batch's mean and sd of log q (summed first) through fixed weights; `value` is this
// share of the batch's loss, whose sum is the loss.
torch::Tensor coverageLossShare(const CoverageTerms& t, double z, int batch, const Cluster& cluster,
                                double& value) {
  const torch::Tensor lq = t.log_q.detach().to(torch::kDouble);
  std::array<double, 2> sums{lq.sum().item<double>(), lq.pow(2).sum().item<double>()};
  cluster.allreduceSum(sums);
  const double n = batch;
  const double mean = sums[0] / n;
  const double sd = std::sqrt(std::max(0.0, (sums[1] - n * mean * mean) / (n - 1.0)));
  const torch::Tensor weight = (t.log_q.detach() - mean) / ((n - 1.0) * std::max(sd, 1e-12));
  const torch::Tensor mean_part =
      (t.log_area.sum() + 2.0 * t.log_q.sum() + 0.1 * t.log_q.pow(2).sum() + 10.0 * t.edge.sum()) /
      n;
  value = mean_part.item<double>() + (cluster.root() ? 2.0 * z * sd : 0.0);
  return mean_part + 2.0 * z * (t.log_q * weight).sum();
}

// Sums every parameter's gradient over the processes (as doubles), with `value` riding along.
void allreduceGradients(const std::vector<torch::Tensor>& params, const Cluster& cluster,
                        double& value) {
  std::vector<double> flat;
  for (const torch::Tensor& p : params) {
    const torch::Tensor g = p.grad().defined() ? p.grad().to(torch::kDouble).contiguous().view(-1)
                                               : torch::zeros({p.numel()}, torch::kDouble);
    const double* d = g.data_ptr<double>();
    flat.insert(flat.end(), d, d + g.numel());
  }
  flat.push_back(value);
  cluster.allreduceSum(flat);
  std::size_t at = 0;
  for (const torch::Tensor& p : params) {
    const torch::Tensor g =
        torch::from_blob(flat.data() + at, {p.numel()}, torch::kDouble).to(torch::kFloat);
    at += static_cast<std::size_t>(p.numel());
    if (p.grad().defined())
      p.mutable_grad().copy_(g.view_as(p));
    else
      p.mutable_grad() = g.view_as(p).clone();
  }
  value = flat.back();
}

}  // namespace

std::vector<double> calibrateModel(NnModel& model, const Dataset& d, const TrainConfig& cfg) {
  if (d.validation.empty())
    throw InvalidInput("dataset has no validation instances");
  if (d.family != model.family() || d.alphas != model.alphas()) {
    throw InvalidInput("dataset is not the model's (family or alphas differ)");
  }
  const std::vector<Task> tasks = validationTasks(d, cfg.validation_tasks, cfg.visible, cfg.seed);
  const Validation v = validate(model, d, tasks, validationJobs(cfg, true));
  std::vector<double> scales = calibrate(v, cfg.calibration_correctness);
  model.setCalibration(scales);
  return scales;
}

namespace {

// Bytes of a training step's activations, forward and backward (3x the forward's): per token
// and layer the attention and feed-forward activations and the attention weights.
double stepMemory(const NnConfig& net, int batch, int visible, Eigen::Index truth) {
  const double tokens = static_cast<double>(batch) * (visible + 1.0);
  const double per_token =
      12.0 * net.d_model + 2.0 * net.feedforward + 2.0 * net.heads * (visible + 1.0);
  return 3.0 * 4.0 * tokens * net.layers * per_token + 16.0 * batch * static_cast<double>(truth);
}

// What a training run does, checked once before any work: the loss, the visible counts and the
// held-out samples per example of the coverage loss.
struct TrainPlan {
  std::string loss;
  bool support = false, coverage = false;
  int vmin = 0, vmax = 0;
  Eigen::Index truth_m = 0;
};

// Throws unless every training instance has the pool and labels the plan needs; returns the
// smallest training pool.
Eigen::Index checkInstances(const Dataset& d, const TrainPlan& p) {
  Eigen::Index min_pool = std::numeric_limits<Eigen::Index>::max();
  for (const DatasetInstance& inst : d.train) {
    min_pool = std::min(min_pool, inst.pool.rows());
    if (p.coverage)
      continue;
    if (inst.labels.size() != d.alphas.size())
      throw InvalidInput("training instance without labels (the mse loss needs them)");
    for (const auto& l : inst.labels) {
      if (l.empty())
        throw InvalidInput("training instance with no label for an alpha");
    }
  }
  if (min_pool < p.vmax + (p.coverage ? 20 : 0))
    throw InvalidInput("training pool smaller than a visible set (plus 20 held-out samples)");
  return min_pool;
}

TrainPlan trainPlan(const Dataset& d, const TrainConfig& cfg) {
  if (d.validation.empty())
    throw InvalidInput("dataset has no validation instances");
  if (cfg.steps < 0 || cfg.batch < 1 || cfg.targets < 1 || cfg.visible < Samples::kMinCount) {
    throw InvalidInput(
        "training needs steps >= 0 (0: the untrained network, calibrated), batch and targets >= 1 "
        "and visible >= 10");
  }
  detail::checkConfig(cfg.net);
  TrainPlan p;
  p.support = detail::supportOutput(cfg.net);
  p.loss = cfg.loss == "auto" ? (p.support ? "coverage" : "mse") : cfg.loss;
  if (p.loss != "mse" && p.loss != "coverage")
    throw InvalidInput("loss must be auto, mse or coverage, not '" + cfg.loss + "'");
  if ((p.loss == "mse") == p.support)
    throw InvalidInput(
        "the multi-label mse loss needs quad output, the coverage loss support output");
  p.coverage = p.loss == "coverage";
  p.vmin = cfg.visible_min > 0 ? cfg.visible_min : cfg.visible;
  p.vmax = cfg.visible_max > 0 ? cfg.visible_max : cfg.visible;
  if (p.vmin < Samples::kMinCount || p.vmax < p.vmin || cfg.visible < p.vmin ||
      cfg.visible > p.vmax)
    throw InvalidInput("training sample counts need 10 <= visible_min <= visible <= visible_max");
  if (p.coverage && !(cfg.coverage_tail_z >= 0.0 && cfg.coverage_truth >= 20))
    throw InvalidInput("coverage loss needs tail_z >= 0 and at least 20 truth samples");
  const Eigen::Index min_pool = checkInstances(d, p);
  p.truth_m = p.coverage ? std::min<Eigen::Index>(cfg.coverage_truth, min_pool - p.vmax) : 0;
  requireMemory(stepMemory(cfg.net, cfg.batch, p.vmax, p.truth_m),
                "a training step (batch, visible_max, network sizes)");
  const int ranks = orLocal(cfg.cluster).size();
  if (cfg.batch < ranks)
    throw InvalidInput("the batch (" + std::to_string(cfg.batch) + ") is smaller than the " +
                       std::to_string(ranks) + " processes it is split over");
  return p;
}

// The normalisation training data gets: "whiten" (per set), "fixed" (one min-max for the whole
// training data: the model serves one known obstacle) or "set".
std::string normalization(const Dataset& d, const TrainConfig& cfg) {
  if (cfg.normalization != "fixed" && cfg.normalization != "set" && cfg.normalization != "auto")
    throw InvalidInput("normalization must be auto, fixed or set");
  const bool whiten = detail::whitened(cfg.net);
  if (whiten && cfg.normalization == "fixed")
    throw InvalidInput("whitened input normalises each set; it has no fixed normaliser");
  if (whiten)
    return "whiten";
  const bool fixed =
      cfg.normalization == "fixed" || (cfg.normalization == "auto" && d.protocol == "paper");
  return fixed ? "fixed" : "set";
}

// An untrained model for the dataset, its network initialised from LibTorch's generator; the
// network and normaliser are shared with the model.
struct Untrained {
  std::shared_ptr<NnModel> model;
  detail::Net net;
  std::optional<detail::Normalizer> norm;
};

Untrained untrainedModel(const Dataset& d, const TrainConfig& cfg, const TrainPlan& p,
                         const std::string& norm) {
  auto impl = std::make_unique<NnModel::Impl>();
  impl->state.config = cfg.net;
  impl->state.family = d.family;
  impl->state.protocol = d.protocol;
  impl->state.alphas = d.alphas;
  impl->state.scales.assign(d.alphas.size(), 1.0);
  if (norm == "whiten") {
    // Whitened models serve the counts they were trained on (docs/learning.md).
    impl->state.visible_min = p.vmin;
    impl->state.visible_max = p.vmax;
  }
  if (norm == "fixed") {
    Point2 lo = Point2::Constant(1e300), hi = Point2::Constant(-1e300);
    for (const DatasetInstance& inst : d.train) {
      lo = lo.cwiseMin(inst.pool.colwise().minCoeff().transpose());
      hi = hi.cwiseMax(inst.pool.colwise().maxCoeff().transpose());
    }
    impl->state.fixed = detail::Normalizer{lo, (hi - lo).cwiseMax(1e-12)};
  }
  impl->net = detail::Net(cfg.net);
  Untrained u{nullptr, impl->net, impl->state.fixed};
  u.model = std::make_shared<NnModel>(std::move(impl));
  return u;
}

// Where training stands: the next step, the loss of every step so far and the batch generator.
struct TrainState {
  int step = 0;
  std::vector<double> trace;
  std::mt19937_64 rng;
};

void resumeTraining(const std::string& path, detail::Net& net, torch::optim::Adam& adam,
                    TrainState& s) {
  const detail::Container c =
      detail::readContainer(path, kCheckpointMagic, kCheckpointVersion, "checkpoint");
  const auto h = nlohmann::json::parse(c.header);
  s.step = h.at("step").get<int>();
  s.trace = h.at("trace").get<std::vector<double>>();
  std::istringstream(h.at("rng").get<std::string>()) >> s.rng;
  fromBytes(c.sections.at(0), [&](auto& a) { net->load(a); });
  fromBytes(c.sections.at(1), [&](auto& a) { adam.load(a); });
}

void saveTraining(const std::string& path, detail::Net& net, torch::optim::Adam& adam,
                  const TrainState& s) {
  detail::Container c;
  std::ostringstream rs;
  rs << s.rng;
  c.header = nlohmann::json{{"step", s.step}, {"trace", s.trace}, {"rng", rs.str()}}.dump();
  c.sections.push_back(archiveBytes([&](auto& a) { net->save(a); }));
  c.sections.push_back(archiveBytes([&](auto& a) { adam.save(a); }));
  detail::writeContainer(path, kCheckpointMagic, kCheckpointVersion, c);
}

// One step's examples: visible sets (and the coverage loss's held-out samples), instances and
// alphas. The coverage loss takes one alpha per batch (its spread term is over the batch).
struct Examples {
  std::vector<PointMatrix> sets, truths;
  std::vector<double> alphas;
  std::vector<std::size_t> instance, alpha;
};

Examples drawExamples(const Dataset& d, const TrainConfig& cfg, const TrainPlan& p,
                      std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> pick_instance(0, d.train.size() - 1);
  std::uniform_int_distribution<std::size_t> pick_alpha(0, d.alphas.size() - 1);
  Examples e;
  const std::size_t batch_alpha = p.coverage ? pick_alpha(rng) : 0;
  const int n = p.vmin == p.vmax ? p.vmin : std::uniform_int_distribution<int>(p.vmin, p.vmax)(rng);
  for (int b = 0; b < cfg.batch; ++b) {
    e.instance.push_back(pick_instance(rng));
    e.alpha.push_back(p.coverage ? batch_alpha : pick_alpha(rng));
    const PointMatrix& pool = d.train[e.instance.back()].pool;
    if (p.coverage) {
      const std::vector<Eigen::Index> idx = shuffledPrefix(pool.rows(), n + p.truth_m, rng);
      e.sets.push_back(pool(std::vector<Eigen::Index>(idx.begin(), idx.begin() + n), Eigen::all));
      e.truths.push_back(pool(std::vector<Eigen::Index>(idx.begin() + n, idx.end()), Eigen::all));
    } else {
      e.sets.push_back(pool(distinctIndices(pool.rows(), n, rng), Eigen::all));
    }
    e.alphas.push_back(d.alphas[e.alpha.back()]);
  }
  return e;
}

// The network and optimiser of a run, and this process's share [lo, hi) of each batch.
struct Trainer {
  Trainer(Untrained u, const TrainConfig& c, const TrainPlan& p)
      : cfg(c),
        plan(p),
        model(std::move(u.model)),
        net(u.net),
        norm(u.norm),
        adam(net->parameters(), torch::optim::AdamOptions(c.learning_rate)),
        cluster(orLocal(c.cluster)),
        ranks(cluster.size()),
        lo(static_cast<int>(static_cast<long>(c.batch) * cluster.rank() / ranks)),
        hi(static_cast<int>(static_cast<long>(c.batch) * (cluster.rank() + 1) / ranks)) {}

  const TrainConfig& cfg;
  const TrainPlan& plan;
  std::shared_ptr<NnModel> model;
  detail::Net net;
  std::optional<detail::Normalizer> norm;
  torch::optim::Adam adam;
  const Cluster& cluster;
  int ranks, lo, hi;
};

// The coverage loss of this process's share of the batch; `l` gets its share's value when split.
torch::Tensor coverageBatchLoss(Trainer& tr, const Dataset& d, const Examples& e,
                                const detail::Batch& batch, const torch::Tensor& out, double& l) {
  // Held-out pool samples in each set's whitened coordinates.
  torch::Tensor truth = torch::empty({tr.hi - tr.lo, static_cast<long>(tr.plan.truth_m), 2});
  float* pt = truth.data_ptr<float>();
  for (int b = tr.lo; b < tr.hi; ++b) {
    const auto k = static_cast<std::size_t>(b);
    detail::writeLocal(e.truths[k], batch.frames[k - tr.lo], pt);
  }
  const CoverageTerms terms = coverageTerms(out, truth, d.alphas[e.alpha.front()], tr.cfg.net);
  return tr.ranks == 1
             ? coverageLoss(terms, tr.cfg.coverage_tail_z)
             : coverageLossShare(terms, tr.cfg.coverage_tail_z, tr.cfg.batch, tr.cluster, l);
}

// Paper Eq. (Loss): the minimum over `targets` labels of the example's alpha (with replacement
// when fewer exist, in its normalised coordinates) of the 8-element MSE. Every process draws
// every example's label order.
torch::Tensor mseBatchLoss(Trainer& tr, const Dataset& d, const Examples& e,
                           const detail::Batch& batch, const torch::Tensor& out,
                           std::mt19937_64& rng, double& l) {
  torch::Tensor target = torch::empty({tr.hi - tr.lo, tr.cfg.targets, 8});
  float* pt = target.data_ptr<float>();
  for (int b = 0; b < tr.cfg.batch; ++b) {
    const auto& labels = d.train[e.instance[b]].labels[e.alpha[b]];
    std::vector<std::size_t> order(labels.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      order[k] = k;
    std::shuffle(order.begin(), order.end(), rng);
    if (b >= tr.lo && b < tr.hi)
      writeTargets(labels, order, tr.cfg.targets, batch.frames[b - tr.lo],
                   detail::whitened(tr.cfg.net), pt);
  }
  const torch::Tensor mse = (out.unsqueeze(1) - target).pow(2).mean(2);  // (B, T)
  const torch::Tensor loss =
      tr.ranks == 1 ? std::get<0>(mse.min(1)).mean()
                    : std::get<0>(mse.min(1)).sum() / static_cast<double>(tr.cfg.batch);
  if (tr.ranks > 1)
    l = loss.item<double>();
  return loss;
}

// One optimiser step at learning rate lr on a fresh batch; returns the batch's loss.
double trainStep(Trainer& tr, const Dataset& d, TrainState& s, double lr) {
  for (auto& group : tr.adam.param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
  const Examples e = drawExamples(d, tr.cfg, tr.plan, s.rng);
  std::vector<const PointMatrix*> ptrs;
  for (int b = tr.lo; b < tr.hi; ++b)
    ptrs.push_back(&e.sets[static_cast<std::size_t>(b)]);
  const std::vector<double> alphas(e.alphas.begin() + tr.lo, e.alphas.begin() + tr.hi);
  const detail::Batch batch = detail::makeBatch(ptrs, alphas, tr.cfg.net, tr.norm);
  const torch::Tensor out = tr.net->forward(batch.points, batch.features);
  double l = 0.0;  // the batch's loss
  const torch::Tensor loss = tr.plan.coverage ? coverageBatchLoss(tr, d, e, batch, out, l)
                                              : mseBatchLoss(tr, d, e, batch, out, s.rng, l);
  tr.adam.zero_grad();
  loss.backward();
  if (tr.ranks > 1)
    allreduceGradients(tr.net->parameters(), tr.cluster, l);
  else
    l = loss.item<double>();
  tr.adam.step();
  return l;
}

// The model's training manifest (docs/learning.md lists the keys).
nlohmann::json trainManifest(const TrainConfig& cfg, const TrainPlan& p, const std::string& norm,
                             const Validation& v, const std::vector<double>& scales,
                             const std::vector<double>& trace, double train_s, int ranks) {
  nlohmann::json tail = nlohmann::json::array();
  for (std::size_t k = trace.size() > 10 ? trace.size() - 10 : 0; k < trace.size(); ++k)
    tail.push_back(trace[k]);
  const auto when = [&](bool on, const nlohmann::json& value) {
    return on ? value : nlohmann::json();
  };
  nlohmann::json m{{"steps", cfg.steps},
                   {"batch", cfg.batch},
                   {"visible", cfg.visible},
                   {"targets", cfg.targets},
                   {"visible_min", p.vmin},
                   {"visible_max", p.vmax},
                   {"loss", p.loss},
                   {"coverage_tail_z", when(p.coverage, cfg.coverage_tail_z)},
                   {"coverage_truth", when(p.coverage, p.truth_m)},
                   {"input", cfg.net.input},
                   {"output", cfg.net.output},
                   {"directions", when(p.support, cfg.net.directions)},
                   {"learning_rate", cfg.learning_rate},
                   {"final_learning_rate", cfg.final_learning_rate},
                   {"threads", cfg.threads},
                   {"normalization", norm},
                   {"seed", cfg.seed},
                   {"validation_tasks_per_alpha", cfg.validation_tasks},
                   {"validation_mae_pp_uncalibrated", v.mae_pp},
                   {"validation_correctness_uncalibrated", v.correctness},
                   {"calibration_correctness", cfg.calibration_correctness},
                   {"calibration_margin_sigmas", cfg.calibration_margin_sigmas},
                   {"scales", scales},
                   {"last_losses", tail},
                   {"train_s", train_s}};
  if (ranks > 1)
    m["ranks"] = ranks;  // data-parallel: the batch was split over this many processes
  return m;
}

double since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::shared_ptr<NnModel> trainModel(const Dataset& d, const TrainConfig& cfg,
                                    const TorchProcess& torch,
                                    const std::function<void(const TrainProgress&)>& progress) {
  const TrainPlan plan = trainPlan(d, cfg);
  const std::string norm = normalization(d, cfg);
  torch.seed(cfg.seed);
  const auto start = std::chrono::steady_clock::now();
  Trainer tr(untrainedModel(d, cfg, plan, norm), cfg, plan);
  TrainState s{0, {}, std::mt19937_64(cfg.seed)};
  if (!cfg.resume.empty())
    resumeTraining(cfg.resume, tr.net, tr.adam, s);
  const std::vector<Task> tasks = validationTasks(d, cfg.validation_tasks, cfg.visible, cfg.seed);
  double loss_sum = 0.0;
  int loss_count = 0;
  tr.net->train();
  for (; s.step < cfg.steps;) {
    // Cosine decay of the learning rate.
    const double lr =
        cfg.final_learning_rate + 0.5 * (cfg.learning_rate - cfg.final_learning_rate) *
                                      (1.0 + std::cos(std::numbers::pi * s.step / cfg.steps));
    s.trace.push_back(trainStep(tr, d, s, lr));
    loss_sum += s.trace.back();
    ++loss_count;
    ++s.step;
    if ((cfg.validate_every > 0 && s.step % cfg.validate_every == 0) || s.step == cfg.steps) {
      tr.net->eval();
      const Validation v = validate(*tr.model, d, tasks, validationJobs(cfg, false));
      tr.net->train();
      if (progress)
        progress(
            {s.step, loss_sum / std::max(1, loss_count), v.mae_pp, v.correctness, since(start)});
      loss_sum = 0.0;
      loss_count = 0;
      if (!cfg.checkpoint.empty() && tr.cluster.root())
        saveTraining(cfg.checkpoint, tr.net, tr.adam, s);
    }
  }
  tr.net->eval();
  const Validation v = validate(*tr.model, d, tasks, validationJobs(cfg, true));
  const std::vector<double> scales = calibrate(v, cfg.calibration_correctness);
  tr.model->setCalibration(scales);
  tr.model->setManifest(
      trainManifest(cfg, plan, norm, v, scales, s.trace, since(start), tr.ranks).dump());
  return tr.model;
}

}  // namespace obspace
