#include <obspace/obstacle_space/error.hpp>
#include <obspace/scenarios/gmm.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace obspace::scenarios {
namespace {

constexpr double kLog2Pi = 1.83787706640934548356;

// log N(x | mean, cov) for every row of data. Plain loops over rows with the inverse Cholesky
// factor: Eigen's matrix products on n x d temporaries spent most of their time allocating.
Eigen::VectorXd logPdf(const Eigen::MatrixXd& data, const Eigen::VectorXd& mean,
                       const Eigen::MatrixXd& cov) {
  const Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success)
    throw InvalidInput("covariance is not positive definite");
  const Eigen::Index d = mean.size();
  const Eigen::MatrixXd L = llt.matrixL();
  const Eigen::MatrixXd Linv =
      L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
  const double constant = -0.5 * (2.0 * L.diagonal().array().log().sum() + d * kLog2Pi);
  Eigen::VectorXd out(data.rows());
  double diff[8], z;
  for (Eigen::Index i = 0; i < data.rows(); ++i) {
    for (Eigen::Index a = 0; a < d; ++a)
      diff[a] = data(i, a) - mean(a);
    double q = 0.0;
    for (Eigen::Index a = 0; a < d; ++a) {
      z = 0.0;
      for (Eigen::Index b = 0; b <= a; ++b)
        z += Linv(a, b) * diff[b];
      q += z * z;
    }
    out(i) = constant - 0.5 * q;
  }
  return out;
}

// Row-wise log(sum(exp(.))) of an n x K matrix.
Eigen::VectorXd logSumExp(const Eigen::MatrixXd& m) {
  const Eigen::VectorXd top = m.rowwise().maxCoeff();
  return top.array() + (m.colwise() - top).array().exp().rowwise().sum().log();
}

// k-means++ seeding, then 10 Lloyd steps: a deterministic, well-spread start for EM. Returns
// each row's cluster.
std::vector<int> kMeansLabels(const Eigen::MatrixXd& data, int k, std::uint64_t seed) {
  const Eigen::Index n = data.rows();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd centers(k, data.cols());
  centers.row(0) = data.row(static_cast<Eigen::Index>(unit(rng) * n) % n);
  Eigen::VectorXd d2 = (data.rowwise() - centers.row(0)).rowwise().squaredNorm();
  for (int j = 1; j < k; ++j) {
    double target = unit(rng) * d2.sum();
    Eigen::Index pick = n - 1;
    for (Eigen::Index i = 0; i < n; ++i) {
      target -= d2(i);
      if (target <= 0.0) {
        pick = i;
        break;
      }
    }
    centers.row(j) = data.row(pick);
    d2 = d2.cwiseMin((data.rowwise() - centers.row(j)).rowwise().squaredNorm());
  }
  std::vector<int> label(static_cast<std::size_t>(n), 0);
  for (int step = 0; step < 10; ++step) {
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index best = 0;
      (centers.rowwise() - data.row(i)).rowwise().squaredNorm().minCoeff(&best);
      label[static_cast<std::size_t>(i)] = static_cast<int>(best);
    }
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k, data.cols());
    Eigen::VectorXd counts = Eigen::VectorXd::Zero(k);
    for (Eigen::Index i = 0; i < n; ++i) {
      sums.row(label[i]) += data.row(i);
      counts(label[i]) += 1.0;
    }
    for (int j = 0; j < k; ++j) {
      if (counts(j) > 0)
        centers.row(j) = sums.row(j) / counts(j);
    }
  }
  return label;
}

// The data's mean and per-column variance (what an empty component restarts from).
struct Moments {
  Eigen::RowVectorXd mu;
  Eigen::VectorXd var;
};

// Component j's weighted covariance about m with responsibilities r (lower triangle summed,
// then mirrored).
Eigen::MatrixXd weightedCovariance(const Eigen::MatrixXd& data, const Eigen::VectorXd& r,
                                   const Eigen::VectorXd& m) {
  const Eigen::Index d = data.cols();
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(d, d);
  double diff[8];
  for (Eigen::Index i = 0; i < data.rows(); ++i) {
    for (Eigen::Index a = 0; a < d; ++a)
      diff[a] = data(i, a) - m(a);
    for (Eigen::Index a = 0; a < d; ++a) {
      for (Eigen::Index b = 0; b <= a; ++b)
        c(a, b) += r(i) * diff[a] * diff[b];
    }
  }
  for (Eigen::Index a = 0; a < d; ++a) {
    for (Eigen::Index b = 0; b < a; ++b)
      c(b, a) = c(a, b);
  }
  return c;
}

// EM's M step: weights, means and regularised covariances from the responsibilities.
void mStep(GaussianMixture& g, const Eigen::MatrixXd& data, const Eigen::MatrixXd& resp,
           const Moments& all, const Eigen::MatrixXd& reg) {
  const Eigen::Index n = data.rows();
  for (int j = 0; j < static_cast<int>(g.weights.size()); ++j) {
    const double nk = resp.col(j).sum();
    if (nk < 1e-9 * static_cast<double>(n)) {  // an empty component: restart it at the mean
      g.weights[j] = 1e-9;
      g.means[j] = all.mu.transpose();
      g.covariances[j] = all.var.asDiagonal();
      continue;
    }
    g.weights[j] = nk / static_cast<double>(n);
    Eigen::VectorXd m = Eigen::VectorXd::Zero(data.cols());
    for (Eigen::Index i = 0; i < n; ++i)
      m += resp(i, j) * data.row(i).transpose();
    m /= nk;
    g.means[j] = m;
    g.covariances[j] = weightedCovariance(data, resp.col(j), m) / nk + reg;
  }
  const double total = std::accumulate(g.weights.begin(), g.weights.end(), 0.0);
  for (double& w : g.weights)
    w /= total;
}

void checkGmmData(const Eigen::MatrixXd& data, int k) {
  if (k < 1)
    throw InvalidInput("GMM needs at least one component");
  if (data.rows() < 2 * k) {
    throw InvalidInput("GMM with " + std::to_string(k) + " components needs at least " +
                       std::to_string(2 * k) + " rows, got " + std::to_string(data.rows()));
  }
  if (!data.allFinite())
    throw InvalidInput("GMM data has NaN or infinite values");
  if (data.cols() < 1 || data.cols() > 8)
    throw InvalidInput("GMM supports 1 to 8 dimensions");
}

}  // namespace

double GaussianMixture::logLikelihood(const Eigen::MatrixXd& data) const {
  Eigen::MatrixXd lp(data.rows(), static_cast<Eigen::Index>(size()));
  for (std::size_t j = 0; j < size(); ++j) {
    lp.col(static_cast<Eigen::Index>(j)) =
        logPdf(data, means[j], covariances[j]).array() + std::log(weights[j]);
  }
  return logSumExp(lp).mean();
}

GaussianMixture fitGmm(const Eigen::MatrixXd& data, const EmOptions& options) {
  const Eigen::Index n = data.rows();
  const Eigen::Index d = data.cols();
  const int k = options.components;
  checkGmmData(data, k);
  Moments all;
  all.mu = data.colwise().mean();
  all.var = (data.rowwise() - all.mu).array().square().colwise().mean().transpose();
  const Eigen::MatrixXd reg =
      (options.regularization * all.var.array().max(1e-300)).matrix().asDiagonal();
  const std::vector<int> label = kMeansLabels(data, k, options.seed);
  Eigen::MatrixXd resp = Eigen::MatrixXd::Zero(n, k);
  for (Eigen::Index i = 0; i < n; ++i)
    resp(i, label[static_cast<std::size_t>(i)]) = 1.0;

  GaussianMixture g;
  g.weights.assign(static_cast<std::size_t>(k), 1.0 / k);
  g.means.assign(static_cast<std::size_t>(k), Eigen::VectorXd::Zero(d));
  g.covariances.assign(static_cast<std::size_t>(k), Eigen::MatrixXd::Identity(d, d));
  mStep(g, data, resp, all, reg);
  double previous = -std::numeric_limits<double>::infinity();
  Eigen::MatrixXd lp(n, k);
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    for (int j = 0; j < k; ++j)
      lp.col(j) = logPdf(data, g.means[j], g.covariances[j]).array() + std::log(g.weights[j]);
    const Eigen::VectorXd norm = logSumExp(lp);
    const double ll = norm.mean();
    resp = (lp.colwise() - norm).array().exp();
    mStep(g, data, resp, all, reg);
    if (ll - previous < options.tolerance * std::max(1.0, std::abs(ll)))
      break;
    previous = ll;
  }
  return g;
}

GaussianMixture condition(const GaussianMixture& joint, const Eigen::VectorXd& input) {
  const int d = joint.dim();
  const int di = static_cast<int>(input.size());
  const int dout = d - di;
  if (di < 1 || dout < 1)
    throw InvalidInput("GMR input must leave at least one output dimension");
  GaussianMixture all;
  std::vector<double> logw;
  for (std::size_t j = 0; j < joint.size(); ++j) {
    const Eigen::VectorXd& m = joint.means[j];
    const Eigen::MatrixXd& s = joint.covariances[j];
    const Eigen::MatrixXd sii = s.topLeftCorner(di, di);
    const Eigen::MatrixXd soi = s.bottomLeftCorner(dout, di);
    const Eigen::VectorXd diff = input - m.head(di);
    const Eigen::MatrixXd gain = sii.llt().solve(soi.transpose()).transpose();  // Soi Sii^-1
    all.means.push_back(m.tail(dout) + gain * diff);
    all.covariances.push_back(s.bottomRightCorner(dout, dout) - gain * soi.transpose());
    logw.push_back(std::log(joint.weights[j]) +
                   logPdf(diff.transpose(), Eigen::VectorXd::Zero(di), sii)(0));
  }
  // Responsibilities for the input; components that cannot explain it (weight <= 1e-12) go.
  const double top = *std::max_element(logw.begin(), logw.end());
  double total = 0.0;
  for (double& lw : logw)
    total += (lw = std::exp(lw - top));
  GaussianMixture out;
  double kept = 0.0;
  for (std::size_t j = 0; j < logw.size(); ++j) {
    if (logw[j] / total <= 1e-12)
      continue;
    out.weights.push_back(logw[j]);
    out.means.push_back(all.means[j]);
    out.covariances.push_back(all.covariances[j]);
    kept += logw[j];
  }
  for (double& w : out.weights)
    w /= kept;
  return out;
}

PointMatrix sampleMixture2d(const GaussianMixture& mixture, Eigen::Index n, std::mt19937_64& rng) {
  if (mixture.dim() != 2)
    throw InvalidInput("sampleMixture2d needs a 2-D mixture");
  std::vector<Eigen::Matrix2d> factors;
  std::vector<double> cumulative;
  double c = 0.0;
  for (std::size_t j = 0; j < mixture.size(); ++j) {
    factors.push_back(Eigen::Matrix2d(mixture.covariances[j]).llt().matrixL());
    cumulative.push_back(c += mixture.weights[j]);
  }
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> z(0.0, 1.0);
  PointMatrix out(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = unit(rng) * c;
    std::size_t j = static_cast<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin());
    j = std::min(j, mixture.size() - 1);
    const double a = z(rng);
    const double b = z(rng);
    out.row(i) =
        (Eigen::Vector2d(mixture.means[j]) + factors[j] * Eigen::Vector2d(a, b)).transpose();
  }
  return out;
}

}  // namespace obspace::scenarios
