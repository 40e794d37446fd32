// Multi-label training of the learned generator (paper Sec. "Multi-label learning and loss
// function"), validation on held-out tasks, calibration, checkpoints.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include <obspace/obstacle_space/error.hpp>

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

std::shared_ptr<NnModel> trainModel(const Dataset& d, const TrainConfig& cfg,
                                    const std::function<void(const TrainProgress&)>& progress) {
  if (d.validation.empty())
    throw InvalidInput("dataset has no validation instances");
  if (cfg.steps < 1 || cfg.batch < 1 || cfg.targets < 1 || cfg.visible < Samples::kMinCount) {
    throw InvalidInput("training needs steps, batch and targets >= 1 and visible >= 10");
  }
  for (const DatasetInstance& inst : d.train) {
    if (inst.labels.size() != d.alphas.size())
      throw InvalidInput("training instance without labels");
    for (const auto& l : inst.labels) {
      if (l.empty())
        throw InvalidInput("training instance with no label for an alpha");
    }
    if (inst.pool.rows() < cfg.visible)
      throw InvalidInput("training pool smaller than a visible set");
  }
  torch::manual_seed(cfg.seed);
  const auto start = std::chrono::steady_clock::now();

  auto impl = std::make_unique<NnModel::Impl>();
  impl->state.config = cfg.net;
  impl->state.family = d.family;
  impl->state.protocol = d.protocol;
  impl->state.alphas = d.alphas;
  impl->state.scales.assign(d.alphas.size(), 1.0);
  const bool fixed =
      cfg.normalization == "fixed" || (cfg.normalization == "auto" && d.protocol == "paper");
  if (cfg.normalization != "fixed" && cfg.normalization != "set" && cfg.normalization != "auto") {
    throw InvalidInput("normalization must be auto, fixed or set");
  }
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
    std::vector<PointMatrix> sets;
    std::vector<double> alphas;
    std::vector<std::size_t> inst, alpha_idx;
    for (int b = 0; b < cfg.batch; ++b) {
      inst.push_back(pick_instance(rng));
      alpha_idx.push_back(pick_alpha(rng));
      const PointMatrix& pool = d.train[inst.back()].pool;
      sets.push_back(pool(distinctIndices(pool.rows(), cfg.visible, rng), Eigen::all));
      alphas.push_back(d.alphas[alpha_idx.back()]);
    }
    std::vector<const PointMatrix*> ptrs;
    for (const PointMatrix& s : sets)
      ptrs.push_back(&s);
    const detail::Batch batch = detail::makeBatch(ptrs, alphas, norm);
    // Targets: `targets` labels of the example's alpha (with replacement when fewer exist),
    // normalised with the example's own min-max.
    torch::Tensor target = torch::empty({cfg.batch, cfg.targets, 8});
    float* pt = target.data_ptr<float>();
    for (int b = 0; b < cfg.batch; ++b) {
      const auto& labels = d.train[inst[b]].labels[alpha_idx[b]];
      std::vector<std::size_t> order(labels.size());
      for (std::size_t k = 0; k < order.size(); ++k)
        order[k] = k;
      std::shuffle(order.begin(), order.end(), rng);
      for (int t = 0; t < cfg.targets; ++t) {
        const Quad& q = labels[order[static_cast<std::size_t>(t) % order.size()]];
        for (int k = 0; k < 4; ++k) {
          *pt++ = static_cast<float>((q[2 * k] - batch.lo[b].x()) / batch.span[b].x());
          *pt++ = static_cast<float>((q[2 * k + 1] - batch.lo[b].y()) / batch.span[b].y());
        }
      }
    }
    const torch::Tensor out = net->forward(batch.points, batch.alpha);  // (B, 8)
    // Paper Eq. (Loss): the minimum over the targets of the 8-element MSE.
    const torch::Tensor mse = (out.unsqueeze(1) - target).pow(2).mean(2);  // (B, T)
    const torch::Tensor loss = std::get<0>(mse.min(1)).mean();
    adam.zero_grad();
    loss.backward();
    adam.step();
    const double l = loss.item<double>();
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
      if (!cfg.checkpoint.empty()) {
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
  model->setManifest(nlohmann::json{
      {"steps", cfg.steps},
      {"batch", cfg.batch},
      {"visible", cfg.visible},
      {"targets", cfg.targets},
      {"learning_rate", cfg.learning_rate},
      {"final_learning_rate", cfg.final_learning_rate},
      {"threads", cfg.threads},
      {"normalization", fixed ? "fixed" : "set"},
      {"seed", cfg.seed},
      {"validation_tasks_per_alpha", cfg.validation_tasks},
      {"validation_mae_pp_uncalibrated", v.mae_pp},
      {"validation_correctness_uncalibrated", v.correctness},
      {"calibration_correctness", cfg.calibration_correctness},
      {"calibration_margin_sigmas", cfg.calibration_margin_sigmas},
      {"scales", scales},
      {"last_losses", trace_tail},
      {"train_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}}
                         .dump());
  return model;
}

}  // namespace obspace
