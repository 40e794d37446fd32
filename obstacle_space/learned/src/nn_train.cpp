// Multi-label training of the learned generator (paper Sec. "Multi-label learning and loss
// function"), validation on held-out tasks, calibration, checkpoints.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include <obspace/obstacle_space/error.hpp>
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

struct Validation {
  double mae_pp = 0.0, correctness = 0.0;
  std::vector<std::vector<ConvexPolygon>> raw;  // [alpha][task] uncalibrated polygons
};

Validation validate(const NnModel& model, const Dataset& d, const std::vector<Task>& tasks) {
  std::vector<const Samples*> sets;
  std::vector<double> alphas;
  for (const Task& t : tasks) {
    sets.push_back(&t.visible);
    alphas.push_back(d.alphas[t.alpha]);
  }
  const std::vector<ConvexPolygon> polys = model.generate(sets, alphas, false);
  Validation v;
  v.raw.resize(d.alphas.size());
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    const double cov = polys[k].coverage(d.validation[tasks[k].instance].truth);
    v.mae_pp += 100.0 * std::abs(cov - alphas[k]);
    v.correctness += cov > alphas[k];
    v.raw[tasks[k].alpha].push_back(polys[k]);
  }
  v.mae_pp /= static_cast<double>(tasks.size());
  v.correctness /= static_cast<double>(tasks.size());
  return v;
}

// Per alpha, the scale about the centroid that puts the wanted share of validation tasks above
// alpha + margin: each task's smallest sufficient scale by bisection, then their quantile. The
// margin, `sigmas` binomial standard errors of a coverage measured on the validation truth,
// keeps a near-constant output from landing a hair under alpha on other truth samples.
std::vector<double> calibrate(const Dataset& d, const std::vector<Task>& tasks, const Validation& v,
                              double correctness, double sigmas) {
  std::vector<double> scales;
  for (std::size_t a = 0; a < d.alphas.size(); ++a) {
    std::vector<double> need;
    std::size_t k = 0;
    for (const Task& t : tasks) {
      if (t.alpha != a)
        continue;
      const ConvexPolygon& p = v.raw[a][k++];
      const PointMatrix& truth = d.validation[t.instance].truth;
      const double alpha = d.alphas[a];
      const double target =
          alpha + sigmas * std::sqrt(alpha * (1.0 - alpha) / static_cast<double>(truth.rows()));
      need.push_back(coverageScale(p, truth, target));
    }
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
  const Validation v = validate(model, d, tasks);
  std::vector<double> scales =
      calibrate(d, tasks, v, cfg.calibration_correctness, cfg.calibration_margin_sigmas);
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

}  // namespace

std::shared_ptr<NnModel> trainModel(const Dataset& d, const TrainConfig& cfg,
                                    const TorchProcess& torch,
                                    const std::function<void(const TrainProgress&)>& progress) {
  if (d.validation.empty())
    throw InvalidInput("dataset has no validation instances");
  if (cfg.steps < 0 || cfg.batch < 1 || cfg.targets < 1 || cfg.visible < Samples::kMinCount) {
    throw InvalidInput(
        "training needs steps >= 0 (0: the untrained network, calibrated), batch and targets >= 1 "
        "and visible >= 10");
  }
  detail::checkConfig(cfg.net);
  const bool support = detail::supportOutput(cfg.net);
  const std::string loss_kind = cfg.loss == "auto" ? (support ? "coverage" : "mse") : cfg.loss;
  if (loss_kind != "mse" && loss_kind != "coverage")
    throw InvalidInput("loss must be auto, mse or coverage, not '" + cfg.loss + "'");
  if ((loss_kind == "mse") == support) {
    throw InvalidInput(
        "the multi-label mse loss needs quad output, the coverage loss support "
        "output");
  }
  const bool coverage = loss_kind == "coverage";
  const int vmin = cfg.visible_min > 0 ? cfg.visible_min : cfg.visible;
  const int vmax = cfg.visible_max > 0 ? cfg.visible_max : cfg.visible;
  if (vmin < Samples::kMinCount || vmax < vmin || cfg.visible < vmin || cfg.visible > vmax)
    throw InvalidInput("training sample counts need 10 <= visible_min <= visible <= visible_max");
  if (coverage && !(cfg.coverage_tail_z >= 0.0 && cfg.coverage_truth >= 20))
    throw InvalidInput("coverage loss needs tail_z >= 0 and at least 20 truth samples");
  Eigen::Index min_pool = std::numeric_limits<Eigen::Index>::max();
  for (const DatasetInstance& inst : d.train) {
    min_pool = std::min(min_pool, inst.pool.rows());
    if (coverage)
      continue;
    if (inst.labels.size() != d.alphas.size())
      throw InvalidInput("training instance without labels (the mse loss needs them)");
    for (const auto& l : inst.labels) {
      if (l.empty())
        throw InvalidInput("training instance with no label for an alpha");
    }
  }
  if (min_pool < vmax + (coverage ? 20 : 0))
    throw InvalidInput("training pool smaller than a visible set (plus 20 held-out samples)");
  const Eigen::Index truth_m =
      coverage ? std::min<Eigen::Index>(cfg.coverage_truth, min_pool - vmax) : 0;
  requireMemory(stepMemory(cfg.net, cfg.batch, vmax, truth_m),
                "a training step (batch, visible_max, network sizes)");
  torch.seed(cfg.seed);
  const auto start = std::chrono::steady_clock::now();

  auto impl = std::make_unique<NnModel::Impl>();
  impl->state.config = cfg.net;
  impl->state.family = d.family;
  impl->state.protocol = d.protocol;
  impl->state.alphas = d.alphas;
  impl->state.scales.assign(d.alphas.size(), 1.0);
  const bool whiten = detail::whitened(cfg.net);
  if (whiten) {
    // Whitened models serve the counts they were trained on (docs/learning.md).
    impl->state.visible_min = vmin;
    impl->state.visible_max = vmax;
  }
  const bool fixed = !whiten && (cfg.normalization == "fixed" ||
                                 (cfg.normalization == "auto" && d.protocol == "paper"));
  if (cfg.normalization != "fixed" && cfg.normalization != "set" && cfg.normalization != "auto") {
    throw InvalidInput("normalization must be auto, fixed or set");
  }
  if (whiten && cfg.normalization == "fixed")
    throw InvalidInput("whitened input normalises each set; it has no fixed normaliser");
  if (fixed) {
    // One min-max for the whole training data: the model serves one known obstacle.
    Point2 lo = Point2::Constant(1e300), hi = Point2::Constant(-1e300);
    for (const DatasetInstance& inst : d.train) {
      lo = lo.cwiseMin(inst.pool.colwise().minCoeff().transpose());
      hi = hi.cwiseMax(inst.pool.colwise().maxCoeff().transpose());
    }
    impl->state.fixed = detail::Normalizer{lo, (hi - lo).cwiseMax(1e-12)};
  }
  const std::optional<detail::Normalizer> norm = impl->state.fixed;
  impl->net = detail::Net(cfg.net);
  detail::Net net = impl->net;
  auto model = std::make_shared<NnModel>(std::move(impl));
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(cfg.learning_rate));
  const Cluster& cluster = orLocal(cfg.cluster);
  const int ranks = cluster.size();
  if (cfg.batch < ranks)
    throw InvalidInput("the batch (" + std::to_string(cfg.batch) + ") is smaller than the " +
                       std::to_string(ranks) + " processes it is split over");
  const std::vector<torch::Tensor> params = net->parameters();
  std::mt19937_64 rng(cfg.seed);
  int step0 = 0;
  std::vector<double> trace;

  if (!cfg.resume.empty()) {
    const detail::Container c =
        detail::readContainer(cfg.resume, kCheckpointMagic, kCheckpointVersion, "checkpoint");
    const auto h = nlohmann::json::parse(c.header);
    step0 = h.at("step").get<int>();
    trace = h.at("trace").get<std::vector<double>>();
    std::istringstream(h.at("rng").get<std::string>()) >> rng;
    fromBytes(c.sections.at(0), [&](auto& a) { net->load(a); });
    fromBytes(c.sections.at(1), [&](auto& a) { adam.load(a); });
  }

  const std::vector<Task> tasks = validationTasks(d, cfg.validation_tasks, cfg.visible, cfg.seed);
  std::uniform_int_distribution<std::size_t> pick_instance(0, d.train.size() - 1);
  std::uniform_int_distribution<std::size_t> pick_alpha(0, d.alphas.size() - 1);
  double loss_sum = 0.0;
  int loss_count = 0;
  net->train();
  for (int step = step0; step < cfg.steps; ++step) {
    // Cosine decay of the learning rate.
    const double lr =
        cfg.final_learning_rate + 0.5 * (cfg.learning_rate - cfg.final_learning_rate) *
                                      (1.0 + std::cos(std::numbers::pi * step / cfg.steps));
    for (auto& group : adam.param_groups()) {
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    }
    std::vector<PointMatrix> sets, truths;
    std::vector<double> alphas;
    std::vector<std::size_t> inst, alpha_idx;
    // The coverage loss takes one alpha per batch (its spread term is over the batch).
    const std::size_t batch_alpha = coverage ? pick_alpha(rng) : 0;
    const int n = vmin == vmax ? vmin : std::uniform_int_distribution<int>(vmin, vmax)(rng);
    for (int b = 0; b < cfg.batch; ++b) {
      inst.push_back(pick_instance(rng));
      alpha_idx.push_back(coverage ? batch_alpha : pick_alpha(rng));
      const PointMatrix& pool = d.train[inst.back()].pool;
      if (coverage) {
        const std::vector<Eigen::Index> idx = shuffledPrefix(pool.rows(), n + truth_m, rng);
        sets.push_back(pool(std::vector<Eigen::Index>(idx.begin(), idx.begin() + n), Eigen::all));
        truths.push_back(pool(std::vector<Eigen::Index>(idx.begin() + n, idx.end()), Eigen::all));
      } else {
        sets.push_back(pool(distinctIndices(pool.rows(), n, rng), Eigen::all));
      }
      alphas.push_back(d.alphas[alpha_idx.back()]);
    }
    // This process's contiguous share [lo, hi) of the batch (all of it alone).
    const int lo = static_cast<int>(static_cast<long>(cfg.batch) * cluster.rank() / ranks);
    const int hi = static_cast<int>(static_cast<long>(cfg.batch) * (cluster.rank() + 1) / ranks);
    const int local = hi - lo;
    std::vector<const PointMatrix*> ptrs;
    for (int b = lo; b < hi; ++b)
      ptrs.push_back(&sets[static_cast<std::size_t>(b)]);
    const std::vector<double> local_alphas(alphas.begin() + lo, alphas.begin() + hi);
    const detail::Batch batch = detail::makeBatch(ptrs, local_alphas, cfg.net, norm);
    const torch::Tensor out = net->forward(batch.points, batch.features);
    torch::Tensor loss;
    double l = 0.0;  // the batch's loss
    if (coverage) {
      // Held-out pool samples in each set's whitened coordinates.
      torch::Tensor truth = torch::empty({local, static_cast<long>(truth_m), 2});
      float* pt = truth.data_ptr<float>();
      for (int b = lo; b < hi; ++b) {
        const auto k = static_cast<std::size_t>(b);
        detail::writeLocal(truths[k], batch.frames[k - lo], pt);
      }
      const CoverageTerms terms = coverageTerms(out, truth, d.alphas[batch_alpha], cfg.net);
      loss = ranks == 1 ? coverageLoss(terms, cfg.coverage_tail_z)
                        : coverageLossShare(terms, cfg.coverage_tail_z, cfg.batch, cluster, l);
    } else {
      // Targets: `targets` labels of the example's alpha (with replacement when fewer exist),
      // in the example's normalised coordinates. Every process draws every example's order.
      torch::Tensor target = torch::empty({local, cfg.targets, 8});
      float* pt = target.data_ptr<float>();
      for (int b = 0; b < cfg.batch; ++b) {
        const auto& labels = d.train[inst[b]].labels[alpha_idx[b]];
        std::vector<std::size_t> order(labels.size());
        for (std::size_t k = 0; k < order.size(); ++k)
          order[k] = k;
        std::shuffle(order.begin(), order.end(), rng);
        if (b >= lo && b < hi)
          writeTargets(labels, order, cfg.targets, batch.frames[b - lo], whiten, pt);
      }
      // Paper Eq. (Loss): the minimum over the targets of the 8-element MSE.
      const torch::Tensor mse = (out.unsqueeze(1) - target).pow(2).mean(2);  // (B, T)
      loss = ranks == 1 ? std::get<0>(mse.min(1)).mean()
                        : std::get<0>(mse.min(1)).sum() / static_cast<double>(cfg.batch);
      if (ranks > 1)
        l = loss.item<double>();
    }
    adam.zero_grad();
    loss.backward();
    if (ranks > 1)
      allreduceGradients(params, cluster, l);
    else
      l = loss.item<double>();
    adam.step();
    trace.push_back(l);
    loss_sum += l;
    ++loss_count;

    const bool last = step + 1 == cfg.steps;
    if ((cfg.validate_every > 0 && (step + 1) % cfg.validate_every == 0) || last) {
      net->eval();
      const Validation v = validate(*model, d, tasks);
      net->train();
      TrainProgress p;
      p.step = step + 1;
      p.loss = loss_sum / std::max(1, loss_count);
      p.validation_mae_pp = v.mae_pp;
      p.validation_correctness = v.correctness;
      p.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      loss_sum = 0.0;
      loss_count = 0;
      if (progress)
        progress(p);
      if (!cfg.checkpoint.empty() && cluster.root()) {
        detail::Container c;
        std::ostringstream rs;
        rs << rng;
        c.header = nlohmann::json{{"step", step + 1}, {"trace", trace}, {"rng", rs.str()}}.dump();
        c.sections.push_back(archiveBytes([&](auto& a) { net->save(a); }));
        c.sections.push_back(archiveBytes([&](auto& a) { adam.save(a); }));
        detail::writeContainer(cfg.checkpoint, kCheckpointMagic, kCheckpointVersion, c);
      }
    }
  }
  net->eval();
  const Validation v = validate(*model, d, tasks);
  std::vector<double> scales =
      calibrate(d, tasks, v, cfg.calibration_correctness, cfg.calibration_margin_sigmas);
  model->setCalibration(scales);
  nlohmann::json trace_tail = nlohmann::json::array();
  for (std::size_t k = trace.size() > 10 ? trace.size() - 10 : 0; k < trace.size(); ++k) {
    trace_tail.push_back(trace[k]);
  }
  nlohmann::json manifest{
      {"steps", cfg.steps},
      {"batch", cfg.batch},
      {"visible", cfg.visible},
      {"targets", cfg.targets},
      {"visible_min", vmin},
      {"visible_max", vmax},
      {"loss", loss_kind},
      {"coverage_tail_z", coverage ? nlohmann::json(cfg.coverage_tail_z) : nlohmann::json()},
      {"coverage_truth", coverage ? nlohmann::json(truth_m) : nlohmann::json()},
      {"input", cfg.net.input},
      {"output", cfg.net.output},
      {"directions", support ? nlohmann::json(cfg.net.directions) : nlohmann::json()},
      {"learning_rate", cfg.learning_rate},
      {"final_learning_rate", cfg.final_learning_rate},
      {"threads", cfg.threads},
      {"normalization", whiten ? "whiten" : (fixed ? "fixed" : "set")},
      {"seed", cfg.seed},
      {"validation_tasks_per_alpha", cfg.validation_tasks},
      {"validation_mae_pp_uncalibrated", v.mae_pp},
      {"validation_correctness_uncalibrated", v.correctness},
      {"calibration_correctness", cfg.calibration_correctness},
      {"calibration_margin_sigmas", cfg.calibration_margin_sigmas},
      {"scales", scales},
      {"last_losses", trace_tail},
      {"train_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  if (ranks > 1)
    manifest["ranks"] = ranks;  // data-parallel: the batch was split over this many processes
  model->setManifest(manifest.dump());
  return model;
}

}  // namespace obspace
