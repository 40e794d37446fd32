// The learned generator: network, inference, model files.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>

#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/files.hpp>

#include "container.hpp"
#include "model_file.hpp"
#include "nn_internal.hpp"

namespace obspace {
namespace detail {

NetImpl::NetImpl(const NnConfig& c) {
  checkConfig(c);
  point_embed = register_module("point_embed", torch::nn::Linear(2, c.d_model));
  alpha_embed = register_module("alpha_embed", torch::nn::Linear(featureCount(c), c.d_model));
  auto layer = torch::nn::TransformerEncoderLayerOptions(c.d_model, c.heads)
                   .dim_feedforward(c.feedforward)
                   .dropout(c.dropout);
  encoder = register_module("encoder", torch::nn::TransformerEncoder(
                                           torch::nn::TransformerEncoderOptions(layer, c.layers)));
  head1 = register_module("head1", torch::nn::Linear(c.d_model, c.head_hidden));
  head2 = register_module("head2", torch::nn::Linear(c.head_hidden, outputCount(c)));
  torch::NoGradGuard guard;
  head2->weight.mul_(0.1);
  if (supportOutput(c)) {
    // Centre 0 and every support distance at the Gaussian radius: a Gaussian fit's region.
    head2->bias.zero_();
  } else {
    // The square [0.1, 0.9]^2 in canonical order, a sensible prior in min-max space.
    head2->bias.copy_(torch::tensor({0.1, 0.1, 0.9, 0.1, 0.9, 0.9, 0.1, 0.9}));
  }
}

torch::Tensor NetImpl::forward(const torch::Tensor& points, const torch::Tensor& features) {
  const torch::Tensor p = point_embed(points);                 // (B, N, d)
  const torch::Tensor a = alpha_embed(features).unsqueeze(1);  // (B, 1, d)
  torch::Tensor x = torch::cat({a, p}, 1).transpose(0, 1);     // (N + 1, B, d): LibTorch 1.13
  x = encoder(x);
  return head2(torch::gelu(head1(x[0])));
}

namespace {

// Mean and principal axes scaled to unit variance, each axis's sign chosen so the third moment
// along it is >= 0: rotation, scale, anisotropy and reflections are factored out.
SetFrame whiteningFrame(const PointMatrix& s) {
  const Point2 mean = s.colwise().mean().transpose();
  const PointMatrix centred = s.rowwise() - mean.transpose();
  const Eigen::Matrix2d cov = centred.transpose() * centred / static_cast<double>(s.rows() - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Matrix2d u;
  u.col(0) = eig.eigenvectors().col(1);  // major axis first
  u.col(1) = eig.eigenvectors().col(0);
  const double l1 = std::max(eig.eigenvalues()(1), 1e-300);
  const double l2 = std::max(eig.eigenvalues()(0), 1e-12 * l1);
  const Eigen::Vector2d sd(std::sqrt(l1), std::sqrt(l2));
  const Eigen::ArrayXXd w = ((centred * u).array().rowwise() / sd.transpose().array());
  for (int j = 0; j < 2; ++j) {
    if (w.col(j).cube().sum() < 0.0)
      u.col(j) = -u.col(j);
  }
  return SetFrame{mean, u * sd.asDiagonal()};
}

}  // namespace

SetFrame setFrame(const PointMatrix& s, const NnConfig& c, const std::optional<Normalizer>& fixed) {
  if (whitened(c))
    return whiteningFrame(s);
  const Point2 lo = fixed ? fixed->lo : Point2(s.colwise().minCoeff().transpose());
  const Point2 span =
      fixed ? fixed->span : Point2((s.colwise().maxCoeff().transpose() - lo).cwiseMax(1e-12));
  SetFrame f;
  f.origin = lo;
  f.A = span.asDiagonal();
  return f;
}

void writeLocal(const PointMatrix& points, const SetFrame& f, float*& out) {
  const Eigen::Matrix2d inv = f.A.inverse();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Point2 w = inv * (points.row(i).transpose() - f.origin);
    *out++ = static_cast<float>(w.x());
    *out++ = static_cast<float>(w.y());
  }
}

Batch makeBatch(const std::vector<const PointMatrix*>& sets, const std::vector<double>& alphas,
                const NnConfig& c, const std::optional<Normalizer>& fixed) {
  const std::size_t b = sets.size();
  const Eigen::Index n = sets.front()->rows();
  const int nf = featureCount(c);
  Batch out;
  out.points = torch::empty({static_cast<long>(b), n, 2});
  out.features = torch::empty({static_cast<long>(b), nf});
  float* pp = out.points.data_ptr<float>();
  float* pf = out.features.data_ptr<float>();
  for (std::size_t k = 0; k < b; ++k) {
    const PointMatrix& s = *sets[k];
    const SetFrame f = setFrame(s, c, fixed);
    out.frames.push_back(f);
    if (whitened(c)) {
      writeLocal(s, f, pp);
    } else {
      const Point2 lo = f.origin, span = f.A.diagonal();
      for (Eigen::Index i = 0; i < n; ++i) {
        *pp++ = static_cast<float>((s(i, 0) - lo.x()) / span.x());
        *pp++ = static_cast<float>((s(i, 1) - lo.y()) / span.y());
      }
    }
    *pf++ = static_cast<float>(alphaFeature(alphas[k]));
    if (whitened(c)) {
      // Anisotropy (the whitening divides it out) and the count, both of order 1.
      const double ratio = f.A.col(0).norm() / f.A.col(1).norm();
      *pf++ = static_cast<float>(0.5 * std::log(ratio));
      *pf++ = static_cast<float>(std::log(static_cast<double>(n) / 100.0));
    }
    if (scaleFeatures(c)) {
      *pf++ = static_cast<float>(0.25 * std::log(f.A.col(0).norm()));
      *pf++ = static_cast<float>(0.25 * std::log(f.A.col(1).norm()));
    }
  }
  return out;
}

namespace {

ConvexPolygon hullOrBox(const std::vector<Point2>& v, const SetFrame& f) {
  try {
    return ConvexPolygon::convexHull(v);
  } catch (const InvalidInput&) {
    // (Nearly) collinear outputs: fall back to a small box around their centre.
    Point2 c = Point2::Zero();
    for (const Point2& p : v)
      c += p / static_cast<double>(v.size());
    const Point2 e1 = 0.01 * f.A.col(0), e2 = 0.01 * f.A.col(1);
    return ConvexPolygon::parallelogram(c - 0.5 * (e1 + e2), e1, e2);
  }
}

// {y : u_k . (y - c) <= rho_k}: its vertices are where consecutive edges of the hull of the
// dual points u_k / rho_k meet (polar duality), counter-clockwise.
std::vector<Point2> supportVertices(const float* row, int k_dirs, double alpha) {
  const Point2 c(row[0], row[1]);
  std::vector<Point2> dual;
  for (int k = 0; k < k_dirs; ++k) {
    const double th = 2.0 * std::numbers::pi * k / k_dirs;
    const double rho = gaussRadius(alpha) * std::exp(std::clamp<double>(row[2 + k], -10.0, 10.0));
    dual.emplace_back(std::cos(th) / rho, std::sin(th) / rho);
  }
  const ConvexPolygon hull = ConvexPolygon::convexHull(dual);
  const std::vector<Point2>& h = hull.vertices();
  std::vector<Point2> v;
  for (std::size_t j = 0; j < h.size(); ++j) {
    const Point2& a = h[j];
    const Point2& b = h[(j + 1) % h.size()];
    Eigen::Matrix2d m;
    m << a.x(), a.y(), b.x(), b.y();
    v.push_back(c + m.inverse() * Point2(1.0, 1.0));
  }
  return v;
}

}  // namespace

ConvexPolygon outputPolygon(const float* row, const SetFrame& f, const NnConfig& c, double alpha,
                            int* repaired) {
  std::vector<Point2> v;
  if (supportOutput(c)) {
    for (const Point2& y : supportVertices(row, c.directions, alpha))
      v.push_back(f.origin + f.A * y);
    if (f.A.determinant() < 0.0)
      std::reverse(v.begin(), v.end());
    try {
      return ConvexPolygon(v);
    } catch (const InvalidInput&) {
      return hullOrBox(v, f);  // only when mapping back loses precision; not a repair
    }
  }
  for (int k = 0; k < 4; ++k)
    v.push_back(f.origin + f.A * Point2(row[2 * k], row[2 * k + 1]));
  try {
    return ConvexPolygon(v);
  } catch (const InvalidInput&) {
  }
  if (repaired)
    ++*repaired;
  return hullOrBox(v, f);
}

}  // namespace detail

namespace {

// Calibration scale at alpha: linear interpolation between the trained alphas, clamped.
double scaleAt(const std::vector<double>& alphas, const std::vector<double>& scales, double a) {
  if (alphas.empty())
    return 1.0;
  if (a <= alphas.front())
    return scales.front();
  for (std::size_t k = 1; k < alphas.size(); ++k) {
    if (a <= alphas[k]) {
      const double t = (a - alphas[k - 1]) / (alphas[k] - alphas[k - 1]);
      return scales[k - 1] + t * (scales[k] - scales[k - 1]);
    }
  }
  return scales.back();
}

}  // namespace

NnModel::NnModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NnModel::~NnModel() = default;

const std::string& NnModel::family() const {
  return impl_->state.family;
}
const std::string& NnModel::protocol() const {
  return impl_->state.protocol;
}
std::pair<int, int> NnModel::acceptedCounts() const {
  return {impl_->state.visible_min, impl_->state.visible_max};
}
std::string NnModel::manifest() const {
  return impl_->state.manifest;
}
void NnModel::setManifest(std::string json) {
  impl_->state.manifest = std::move(json);
  impl_->state.checksum = 0;  // the file's bytes change
}
const std::vector<double>& NnModel::alphas() const {
  return impl_->state.alphas;
}
const std::vector<double>& NnModel::scales() const {
  return impl_->state.scales;
}
void NnModel::setCalibration(std::vector<double> scales) {
  impl_->state.checksum = 0;  // the file's bytes change
  if (scales.size() != impl_->state.alphas.size())
    throw InvalidInput("one scale per alpha is needed");
  for (double s : scales) {
    if (!(s > 0.0) || !std::isfinite(s))
      throw InvalidInput("calibration scales must be positive");
  }
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->state.scales = std::move(scales);
}

namespace {
// The model file's bytes (the caller holds the model's mutex).
std::string modelBytes(const NnModel::Impl& impl) {
  detail::Container c;
  c.header = detail::modelHeaderJson(impl.state);
  torch::serialize::OutputArchive archive;
  impl.net->save(archive);
  std::ostringstream bytes;
  archive.save_to(bytes);
  c.sections.push_back(bytes.str());
  return detail::containerBytes(detail::kModelMagic, detail::kModelVersion, c);
}
}  // namespace

void NnModel::save(const std::filesystem::path& path) const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  const std::string bytes = modelBytes(*impl_);
  writeFileAtomically(path.string(), bytes);
  impl_->state.checksum = fnv1a(bytes);
  impl_->state.file_name = path.filename().string();
}

std::uint64_t NnModel::checksum() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->state.checksum == 0)
    impl_->state.checksum = fnv1a(modelBytes(*impl_));
  return impl_->state.checksum;
}

const std::string& NnModel::fileName() const {
  return impl_->state.file_name;
}

const FitRecord& NnModel::fit() const {
  return impl_->state.fit;
}

void NnModel::setFit(FitRecord fit) {
  detail::checkFit(fit, "fit record");
  if (fit.empty())
    throw InvalidInput("fit record: no alphas");
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->state.fit = std::move(fit);
  impl_->state.checksum = 0;  // the file's bytes change
}

double NnModel::fitThreshold(double alpha) const {
  const FitRecord& f = impl_->state.fit;
  if (f.empty() || alpha < f.alphas.front() - 1e-12)
    return -std::numeric_limits<double>::infinity();
  return scaleAt(f.alphas, f.coverage_q001, alpha) - kFitMargin;
}

std::shared_ptr<NnModel> NnModel::load(const std::filesystem::path& path) {
  const detail::Container c =
      detail::readContainer(path, detail::kModelMagic, detail::kModelVersion, "model");
  auto impl = std::make_unique<Impl>();
  impl->state = detail::parseModelHeader(c, path.string());
  impl->state.checksum = c.file_fnv1a64;
  impl->state.file_name = path.filename().string();
  impl->net = detail::Net(impl->state.config);
  // LibTorch's archive replaces each tensor whatever its shape: the shapes the header's network
  // has are checked after loading, and every weight must be finite.
  std::vector<std::vector<std::int64_t>> shapes;
  for (const torch::Tensor& t : impl->net->parameters())
    shapes.push_back(t.sizes().vec());
  try {
    std::istringstream bytes(c.sections[0]);
    torch::serialize::InputArchive archive;
    archive.load_from(bytes);
    impl->net->load(archive);
  } catch (const c10::Error& e) {
    throw InvalidInput(path.string() + ": model weights do not load (" +
                       std::string(e.what_without_backtrace()) + ")");
  }
  const std::vector<torch::Tensor> loaded = impl->net->parameters();
  for (std::size_t k = 0; k < loaded.size(); ++k) {
    if (k >= shapes.size() || loaded[k].sizes().vec() != shapes[k] ||
        loaded[k].scalar_type() != torch::kFloat32) {
      throw InvalidInput(path.string() + ": model weights do not match the header's network");
    }
    if (!torch::isfinite(loaded[k]).all().item<bool>())
      throw InvalidInput(path.string() + ": model weights are not finite");
  }
  impl->net->eval();
  return std::make_shared<NnModel>(std::move(impl));
}

std::vector<ConvexPolygon> NnModel::generate(const std::vector<const Samples*>& samples,
                                             const std::vector<double>& alphas, bool calibrated,
                                             int* repaired) const {
  if (samples.size() != alphas.size())
    throw InvalidInput("one alpha per sample set is needed");
  for (double a : alphas)
    requireAlpha(a);
  const auto [lo, hi] = acceptedCounts();
  for (const Samples* s : samples) {
    if (hi > 0 && (s->size() < lo || s->size() > hi)) {
      throw InvalidInput(
          "the " + impl_->state.family + " nn model was trained for " +
          (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
          " samples, not " + std::to_string(s->size()) + " (docs/learning.md: sample counts)");
    }
  }
  std::vector<std::optional<ConvexPolygon>> out(samples.size());
  // One forward pass per distinct set size.
  std::vector<std::size_t> order(samples.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return samples[a]->size() < samples[b]->size();
  });
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  c10::InferenceMode guard;
  for (std::size_t begin = 0; begin < order.size();) {
    std::size_t end = begin;
    while (end < order.size() && samples[order[end]]->size() == samples[order[begin]]->size())
      ++end;
    std::vector<const PointMatrix*> sets;
    std::vector<double> a;
    for (std::size_t k = begin; k < end; ++k) {
      sets.push_back(&samples[order[k]]->points());
      a.push_back(alphas[order[k]]);
    }
    const NnConfig& cfg = impl_->state.config;
    const detail::Batch batch = detail::makeBatch(sets, a, cfg, impl_->state.fixed);
    const torch::Tensor y = impl_->net->forward(batch.points, batch.features).contiguous();
    const float* rows = y.data_ptr<float>();
    const int width = detail::outputCount(cfg);
    for (std::size_t k = begin; k < end; ++k) {
      const std::size_t i = k - begin;
      ConvexPolygon p =
          detail::outputPolygon(rows + width * i, batch.frames[i], cfg, a[i], repaired);
      if (calibrated) {
        p = detail::scaled(p, scaleAt(impl_->state.alphas, impl_->state.scales, a[i]));
      }
      out[order[k]] = std::move(p);
    }
    begin = end;
  }
  std::vector<ConvexPolygon> result;
  for (auto& p : out)
    result.push_back(std::move(*p));
  return result;
}

namespace {

std::string percent(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100.0 * x);
  return buf;
}

std::string hex64(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

NnModelPtr loadModel(const std::string& name, const NnOptions& o) {
  const std::filesystem::path path = !name.empty()
                                         ? findModel(name, o.model_dirs)
                                         : shippedModelPath(o.family, o.protocol, o.model_dirs);
  NnModelPtr model = NnModel::load(path);
  if (!o.family.empty() && !o.any_family && model->family() != o.family) {
    throw InvalidInput(path.string() + ": model was trained for family '" + model->family() +
                       "', not '" + o.family + "'");
  }
  return model;
}

std::vector<NnModelPtr> loadFor(const NnOptions& o) {
  if (o.model.empty() && o.family.empty())
    throw InvalidInput("nn needs a model file (option model) or a family");
  std::vector<NnModelPtr> models{loadModel(o.model, o)};
  for (const std::string& name : o.ensemble) {
    if (name.empty())
      throw InvalidInput("nn: an empty model name in the ensemble");
    models.push_back(loadModel(name, o));
  }
  return models;
}

// An ensemble's members must make spaces of one kind: the first model's family, protocol and
// accepted counts.
void requireCompatible(const std::vector<NnModelPtr>& models) {
  const NnModel& first = *models.front();
  for (std::size_t k = 1; k < models.size(); ++k) {
    const NnModel& m = *models[k];
    if (m.family() != first.family() || m.protocol() != first.protocol() ||
        m.acceptedCounts() != first.acceptedCounts()) {
      const auto name = [](const NnModel& x) {
        return x.fileName().empty() ? std::string("a model in memory") : x.fileName();
      };
      throw InvalidInput("nn ensemble: " + name(m) + " (" + m.family() + ", " + m.protocol() +
                         ") does not match " + name(first) + " (" + first.family() + ", " +
                         first.protocol() +
                         "): members need one family, protocol and sample "
                         "count range");
    }
  }
}

}  // namespace

NnGenerator::NnGenerator(const NnOptions& options)
    : NnGenerator(loadFor(options), options.fit_check) {}

NnGenerator::NnGenerator(NnModelPtr model, bool fit_check)
    : NnGenerator(std::vector<NnModelPtr>{std::move(model)}, fit_check) {}

NnGenerator::NnGenerator(std::vector<NnModelPtr> models, bool fit_check)
    : models_(std::move(models)), fit_check_(fit_check) {
  if (models_.empty() || std::find(models_.begin(), models_.end(), nullptr) != models_.end())
    throw InvalidInput("nn generator needs a model");
  requireCompatible(models_);
  for (const NnModelPtr& m : models_) {
    if (fit_check_ && m->fit().empty()) {
      const std::string name = m->fileName().empty() ? "the model" : m->fileName();
      throw InvalidInput("nn: " + name +
                         " has no fit record, so spaces that do not fit their samples cannot be "
                         "refused: run `obspace qualify --model FILE` (or set fit_check off)");
    }
  }
}

Identity NnGenerator::identity() const {
  const auto of = [](const NnModel& m) {
    Identity id("nn");
    id.add("model_fnv1a64", hex64(m.checksum()));
    id.add("family", m.family()).add("protocol", m.protocol());
    if (!m.fileName().empty())
      id.note("model", m.fileName());
    return id;
  };
  Identity id = of(model());
  // An ensemble's other members, in order: member2.model_fnv1a64, ... (every output's
  // provenance lists each model an identity names).
  for (std::size_t k = 1; k < models_.size(); ++k)
    id.nest("member" + std::to_string(k + 1), of(*models_[k]));
  return id;
}

Eigen::Index NnGenerator::minSamples() const {
  return std::max<Eigen::Index>(Samples::kMinCount, model().acceptedCounts().first);
}

std::vector<ConvexPolygon> NnGenerator::meanSpaces(const std::vector<const Samples*>& sets,
                                                   double alpha) const {
  const std::vector<double> alphas(sets.size(), alpha);
  std::vector<ConvexPolygon> spaces = model().generate(sets, alphas);
  if (models_.size() == 1)
    return spaces;
  std::vector<std::vector<ConvexPolygon>> members{std::move(spaces)};
  for (std::size_t k = 1; k < models_.size(); ++k)
    members.push_back(models_[k]->generate(sets, alphas));
  std::vector<ConvexPolygon> out;
  out.reserve(sets.size());
  for (std::size_t i = 0; i < sets.size(); ++i) {
    std::vector<ConvexPolygon> of_set;
    for (const auto& m : members)
      of_set.push_back(m[i]);
    out.push_back(minkowskiMean(of_set));
  }
  return out;
}

ConvexPolygon NnGenerator::generate(const Samples& samples, double alpha) const {
  return checked(meanSpaces({&samples}, alpha).front(), samples, alpha);
}

std::vector<ObstacleSpace> NnGenerator::generateSpaces(const std::vector<const Samples*>& sets,
                                                       double alpha) const {
  std::vector<ConvexPolygon> spaces = meanSpaces(sets, alpha);
  std::vector<ObstacleSpace> out;
  out.reserve(spaces.size());
  for (std::size_t k = 0; k < spaces.size(); ++k)
    out.emplace_back(checked(std::move(spaces[k]), *sets[k], alpha));
  return out;
}

ConvexPolygon NnGenerator::checked(ConvexPolygon space, const Samples& samples,
                                   double alpha) const {
  if (!fit_check_)
    return space;
  // An ensemble refuses below its most lenient member's threshold.
  const NnModel* lenient = &model();
  double threshold = lenient->fitThreshold(alpha);
  for (const NnModelPtr& m : models_) {
    if (const double t = m->fitThreshold(alpha); t < threshold) {
      threshold = t;
      lenient = m.get();
    }
  }
  const double held = space.coverage(samples.points());
  if (held < threshold) {
    const FitRecord& f = lenient->fit();
    throw ModelMismatch(
        "nn: this model does not fit these samples: " +
        (lenient->fileName().empty() ? std::string("the model") : lenient->fileName()) +
        (models_.size() > 1 ? " (the ensemble's most lenient member, " : " (") + model().family() +
        ", " + model().protocol() + " protocol) holds " + percent(held) + " of its " +
        std::to_string(samples.size()) + " input samples at alpha " +
        std::to_string(alpha).substr(0, 5) + ", where on its own obstacles the 0.1% quantile is " +
        percent(threshold + kFitMargin) + " over " + std::to_string(f.tasks) +
        " tasks (refused below " + percent(threshold) +
        "; the nn option fit_check=off, obspace --nn-fit-check off, overrides)");
  }
  return space;
}

}  // namespace obspace
