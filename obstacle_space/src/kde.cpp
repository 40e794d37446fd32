#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/kde.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <string>
#include <utility>

#include <fftw3.h>

namespace obspace {
namespace {

// FFTW's planner is process-wide state and not thread-safe: every plan is made and destroyed
// under this one lock (the caches that own plans are not process-wide; this lock is their only
// shared part).
std::mutex& plannerMutex() {
  // Never destroyed: caches that outlive static destruction order (a static registry's) still
  // lock it when their plans are destroyed at exit.
  static std::mutex* const mutex = new std::mutex;
  return *mutex;
}

struct FftwDeleter {
  void operator()(void* p) const { fftw_free(p); }
};
template <typename T>
using FftwBuffer = std::unique_ptr<T[], FftwDeleter>;

template <typename T>
FftwBuffer<T> fftwAlloc(std::size_t count) {
  void* p = fftw_malloc(sizeof(T) * count);
  if (!p)
    throw std::bad_alloc();
  return FftwBuffer<T>(static_cast<T*>(p));
}

}  // namespace

// FFTW plans for one padded size, reused with fftw_execute_dft_* on fresh fftw_malloc'd (so
// equally aligned) arrays.
struct FftPlans {
  fftw_plan forward = nullptr;
  fftw_plan backward = nullptr;
  FftPlans(int n0, int n1) {
    const std::size_t nreal = static_cast<std::size_t>(n0) * n1;
    const std::size_t ncomplex = static_cast<std::size_t>(n0) * (n1 / 2 + 1);
    auto real = fftwAlloc<double>(nreal);
    auto spec = fftwAlloc<fftw_complex>(ncomplex);
    const std::lock_guard<std::mutex> lock(plannerMutex());
    forward = fftw_plan_dft_r2c_2d(n0, n1, real.get(), spec.get(), FFTW_ESTIMATE);
    backward = fftw_plan_dft_c2r_2d(n0, n1, spec.get(), real.get(), FFTW_ESTIMATE);
    if (!forward || !backward) {
      destroy();
      throw std::runtime_error("FFTW could not plan");
    }
  }
  ~FftPlans() {
    const std::lock_guard<std::mutex> lock(plannerMutex());
    destroy();
  }
  FftPlans(const FftPlans&) = delete;
  FftPlans& operator=(const FftPlans&) = delete;

 private:
  void destroy() {
    if (forward)
      fftw_destroy_plan(forward);
    if (backward)
      fftw_destroy_plan(backward);
    forward = backward = nullptr;
  }
};

struct FftPlanCache::Impl {
  mutable std::mutex mutex;
  std::map<std::pair<int, int>, std::unique_ptr<FftPlans>> plans;
  const FftPlans& get(int n0, int n1) {
    const std::lock_guard<std::mutex> lock(mutex);
    auto& slot = plans[{n0, n1}];
    if (!slot)
      slot = std::make_unique<FftPlans>(n0, n1);
    return *slot;
  }
};

FftPlanCache::FftPlanCache() : impl_(std::make_unique<Impl>()) {}
FftPlanCache::~FftPlanCache() = default;

std::size_t FftPlanCache::size() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->plans.size();
}

namespace {

// Smallest size >= n whose prime factors are 2, 3 and 5 (fast for FFTW).
int fftSize(int n) {
  for (int m = std::max(n, 1);; ++m) {
    int r = m;
    for (int p : {2, 3, 5}) {
      while (r % p == 0)
        r /= p;
    }
    if (r == 1)
      return m;
  }
}

// Per-thread FFT buffers, grown on demand and reused: allocating them per estimate made every
// call pay page faults for fresh mmap'd memory (glibc returns large blocks to the OS on free).
struct FftWorkspace {
  std::size_t real_capacity = 0, complex_capacity = 0;
  FftwBuffer<double> data, kern;
  FftwBuffer<fftw_complex> data_hat, kern_hat;
  void reserve(std::size_t nreal, std::size_t ncomplex) {
    if (nreal > real_capacity) {
      data = fftwAlloc<double>(nreal);
      kern = fftwAlloc<double>(nreal);
      real_capacity = nreal;
    }
    if (ncomplex > complex_capacity) {
      data_hat = fftwAlloc<fftw_complex>(ncomplex);
      kern_hat = fftwAlloc<fftw_complex>(ncomplex);
      complex_capacity = ncomplex;
    }
  }
};

// Linear binning onto cell centres: each sample splits its unit weight over the 4 nearest.
const std::vector<double>& binSamples(const PointMatrix& q, const Point2& lo, const Point2& cell,
                                      int n) {
  thread_local std::vector<double> binned;
  binned.assign(static_cast<std::size_t>(n) * n, 0.0);
  for (Eigen::Index s = 0; s < q.rows(); ++s) {
    const double t0 = (q(s, 0) - lo.x()) / cell.x() - 0.5;
    const double t1 = (q(s, 1) - lo.y()) / cell.y() - 0.5;
    const int i = std::clamp(static_cast<int>(std::floor(t0)), 0, n - 2);
    const int j = std::clamp(static_cast<int>(std::floor(t1)), 0, n - 2);
    const double f0 = std::clamp(t0 - i, 0.0, 1.0);
    const double f1 = std::clamp(t1 - j, 0.0, 1.0);
    binned[static_cast<std::size_t>(i) * n + j] += (1 - f0) * (1 - f1);
    binned[static_cast<std::size_t>(i + 1) * n + j] += f0 * (1 - f1);
    binned[static_cast<std::size_t>(i) * n + j + 1] += (1 - f0) * f1;
    binned[static_cast<std::size_t>(i + 1) * n + j + 1] += f0 * f1;
  }
  return binned;
}

// The kernel's reach in cells per axis (4 standard deviations, at most the grid) and the
// zero-padded FFT sizes that keep the convolution from wrapping around.
struct Convolution {
  int n, k0, k1, l0, l1;
  Convolution(int grid, const Point2& sigma, const Point2& cell)
      : n(grid),
        k0(std::min(grid, static_cast<int>(std::ceil(4.0 * sigma.x() / cell.x())))),
        k1(std::min(grid, static_cast<int>(std::ceil(4.0 * sigma.y() / cell.y())))),
        l0(fftSize(grid + 2 * k0)),
        l1(fftSize(grid + 2 * k1)) {}
};

// The binned counts convolved with the Gaussian kernel of bandwidth h_frame by FFT, as cell
// masses that sum to one. FFTW's inverse is unnormalised (factor l0 * l1); the kernel sum and
// the sample count make the cell masses a probability. Round-off can leave tiny negatives:
// they are clamped.
std::vector<double> smoothed(const std::vector<double>& binned, const Convolution& z,
                             const Point2& cell, const Eigen::Matrix2d& h_frame,
                             const FftPlans& plans) {
  const int n = z.n, l0 = z.l0, l1 = z.l1;
  const Eigen::Matrix2d hinv = h_frame.inverse();
  const std::size_t nreal = static_cast<std::size_t>(l0) * l1;
  const std::size_t ncomplex = static_cast<std::size_t>(l0) * (l1 / 2 + 1);
  thread_local FftWorkspace workspace;
  workspace.reserve(nreal, ncomplex);
  double* data = workspace.data.get();
  double* kern = workspace.kern.get();
  fftw_complex* data_hat = workspace.data_hat.get();
  fftw_complex* kern_hat = workspace.kern_hat.get();
  std::fill(data, data + nreal, 0.0);
  std::fill(kern, kern + nreal, 0.0);
  for (int i = 0; i < n; ++i)
    std::copy_n(&binned[static_cast<std::size_t>(i) * n], n,
                &data[static_cast<std::size_t>(i) * l1]);
  for (int a = -z.k0; a <= z.k0; ++a) {
    for (int b = -z.k1; b <= z.k1; ++b) {
      const Eigen::Vector2d d(a * cell.x(), b * cell.y());
      kern[static_cast<std::size_t>((a + l0) % l0) * l1 + (b + l1) % l1] =
          std::exp(-0.5 * d.dot(hinv * d));
    }
  }
  fftw_execute_dft_r2c(plans.forward, data, data_hat);
  fftw_execute_dft_r2c(plans.forward, kern, kern_hat);
  for (std::size_t k = 0; k < ncomplex; ++k) {
    const double re = data_hat[k][0] * kern_hat[k][0] - data_hat[k][1] * kern_hat[k][1];
    const double im = data_hat[k][0] * kern_hat[k][1] + data_hat[k][1] * kern_hat[k][0];
    data_hat[k][0] = re;
    data_hat[k][1] = im;
  }
  fftw_execute_dft_c2r(plans.backward, data_hat, data);
  std::vector<double> weights(static_cast<std::size_t>(n) * n, 0.0);
  double total = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double v = std::max(0.0, data[static_cast<std::size_t>(i) * l1 + j]);
      weights[static_cast<std::size_t>(i) * n + j] = v;
      total += v;
    }
  }
  for (double& w : weights)
    w /= total;
  return weights;
}

}  // namespace

void validate(const KdeOptions& options) {
  if (options.grid_size < 16 || options.grid_size > 2048) {
    throw InvalidInput("KDE grid size must be in [16, 2048], got " +
                       std::to_string(options.grid_size));
  }
  if (!std::isfinite(options.bandwidth_scale) || options.bandwidth_scale <= 0.0) {
    throw InvalidInput("KDE bandwidth scale must be a positive number");
  }
  if (!std::isfinite(options.padding) || options.padding < 3.0 || options.padding > 20.0) {
    throw InvalidInput("KDE padding must be in [3, 20] kernel standard deviations");
  }
}

Eigen::Matrix2d bandwidthMatrix(const Samples& samples, const KdeOptions& options) {
  // Scott (d = 2): h = n^(-1/6); Silverman: (4 / (d + 2))^(1/(d+4)) n^(-1/(d+4)), also n^(-1/6).
  const double n = static_cast<double>(samples.size());
  const double h = options.bandwidth_scale * std::pow(n, -1.0 / 6.0);
  return h * h * samples.covariance();
}

KdeGrid::KdeGrid(const Samples& samples, const Frame& frame, const KdeOptions& options,
                 const FftPlanCache* cache)
    : frame_(frame), n_(options.grid_size) {
  validate(options);
  const PointMatrix q = frame.toFrame(samples.points());
  const Eigen::Matrix2d binv = frame.basis().inverse();
  const Eigen::Matrix2d h_frame = binv * bandwidthMatrix(samples, options) * binv.transpose();
  const Point2 sigma(std::sqrt(h_frame(0, 0)), std::sqrt(h_frame(1, 1)));

  const Point2 qmin = q.colwise().minCoeff().transpose();
  const Point2 qmax = q.colwise().maxCoeff().transpose();
  lo_ = qmin - options.padding * sigma;
  const Point2 hi = qmax + options.padding * sigma;
  cell_ = (hi - lo_) / static_cast<double>(n_);
  if (!(cell_.x() > 0.0 && cell_.y() > 0.0) || !cell_.allFinite() || !lo_.allFinite())
    throw InvalidInput("the samples are too concentrated for a KDE grid in this frame");

  const Convolution z(n_, sigma, cell_);
  std::unique_ptr<FftPlans> own;  // without a cache: plans for this estimate alone
  const FftPlans& plans = cache != nullptr ? cache->impl_->get(z.l0, z.l1)
                                           : *(own = std::make_unique<FftPlans>(z.l0, z.l1));
  weights_ = smoothed(binSamples(q, lo_, cell_, n_), z, cell_, h_frame, plans);
}

ConvexPolygon KdeGrid::boxPolygon(int i0, int j0, int i1, int j1) const {
  const Point2 q0(lo_.x() + i0 * cell_.x(), lo_.y() + j0 * cell_.y());
  const Point2 q1(lo_.x() + (i1 + 1) * cell_.x(), lo_.y() + (j1 + 1) * cell_.y());
  const Point2 corner = frame_.toWorld(q0);
  const Point2 e1 = frame_.toWorld(Point2(q1.x() - q0.x(), 0.0));
  const Point2 e2 = frame_.toWorld(Point2(0.0, q1.y() - q0.y()));
  return ConvexPolygon::parallelogram(corner, e1, e2);
}

std::vector<int> KdeGrid::cellsByWeight() const {
  // Sort (weight, index) pairs by weight, then index: a total order, so deterministic, and
  // cheaper than an indirect stable sort.
  std::vector<std::pair<double, int>> keyed(weights_.size());
  for (std::size_t k = 0; k < weights_.size(); ++k)
    keyed[k] = {-weights_[k], static_cast<int>(k)};
  std::sort(keyed.begin(), keyed.end());
  std::vector<int> order(keyed.size());
  for (std::size_t k = 0; k < keyed.size(); ++k)
    order[k] = keyed[k].second;
  return order;
}

double KdeGrid::hdrArea(double alpha) const {
  requireAlpha(alpha);
  std::vector<double> w = weights_;
  std::sort(w.begin(), w.end(), std::greater<>());
  double mass = 0.0;
  std::size_t cells = 0;
  while (cells < w.size() && mass < alpha)
    mass += w[cells++];
  return static_cast<double>(cells) * cellArea();
}

}  // namespace obspace
