// EMK pooling with constrained kernel SVD and a spatial pyramid (see emk.h).
#include "kdes/pooling/emk.h"

#include <cblas.h>
#include <omp.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>

#include "kdes/core/kernels.h"
#include "word_kernel_exp.h"

namespace kdes::pooling {
namespace {

// Frames are pooled in parallel by OpenMP, so OpenBLAS must never start its own threads
// inside (oversubscription, and a thread-count-dependent split). Its thread count is a
// process-wide setting: it is set to 1 once, the first time the pooling layer uses BLAS.
// One-threaded OpenBLAS calls are reentrant and deterministic.
void useSingleThreadedBlas() {
  static std::once_flag once;
  std::call_once(once, [] { openblas_set_num_threads(1); });
}

// k (K x n, column-major, leading dimension K): k(x_j, b_k) = exp(-gamma ||x_j - b_k||^2),
// the squared distances formed in double (emk.h, Precision), the exponentials in float;
// best[j] (if non-null) receives each column's first argmax.
void wordKernelsInto(const Eigen::MatrixXd& words, const Eigen::VectorXd& word_sqnorms, const float* X, Eigen::Index n,
                     float gamma, float* k, int* best) {
  const auto d = static_cast<int>(words.rows());
  const auto K = static_cast<int>(words.cols());
  if (n == 0) return;
  useSingleThreadedBlas();
  const Eigen::MatrixXd Xd = Eigen::Map<const Eigen::MatrixXf>(X, d, n).cast<double>();
  Eigen::MatrixXd dots(K, n);
  cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, K, static_cast<int>(n), d, 1.0, words.data(), d, Xd.data(), d,
              0.0, dots.data(), K);
  std::vector<float> d2(static_cast<std::size_t>(K));
  for (Eigen::Index j = 0; j < n; ++j) {
    const double xn = Xd.col(j).squaredNorm();
    for (int w = 0; w < K; ++w) d2[w] = static_cast<float>(std::max(word_sqnorms[w] + xn - 2.0 * dots(w, j), 0.0));
    // wordKernelColumn computes exp(-gamma max(n_w + xn - 2 c_w, 0)): with n = d2 and c = xn = 0, exp(-gamma d2).
    float* col = k + j * K;
    std::fill(col, col + K, 0.f);
    const int b = detail::wordKernelColumn(col, d2.data(), 0.f, gamma, static_cast<std::size_t>(K));
    if (best) best[j] = b;
  }
}

}  // namespace

Eigen::MatrixXd emkProjection(const Eigen::MatrixXf& words, double gamma, double ridge) {
  const Eigen::MatrixXd B = words.cast<double>();
  Eigen::MatrixXd KB = core::gaussianKernel(B, B, gamma);
  KB.diagonal().array() += ridge;
  Eigen::LLT<Eigen::MatrixXd> llt(KB);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("EMK: the word Gram matrix K_B + " + std::to_string(ridge) +
                             " I is not positive definite (duplicate words? use a larger ridge)");
  Eigen::MatrixXd inv = llt.solve(Eigen::MatrixXd::Identity(KB.rows(), KB.cols()));
  inv = 0.5 * (inv + inv.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt_inv(inv);
  if (llt_inv.info() != Eigen::Success)
    throw std::runtime_error(
        "EMK: inv(K_B) is not numerically positive definite (K_B too ill-conditioned; "
        "use a larger ridge or fewer words)");
  // inv = L L^T = U^T U with U = L^T upper: MATLAB's chol(inv(K_B)).
  return llt_inv.matrixU();
}

void powerTransformInPlace(Eigen::MatrixXf& X, double alpha) {
  const float a = static_cast<float>(alpha);
  X = X.unaryExpr([a](float v) { return v >= 0 ? std::pow(v, a) : -std::pow(-v, a); });
}

Eigen::MatrixXf powerTransform(const Eigen::MatrixXf& X, double alpha) {
  Eigen::MatrixXf Y = X;
  powerTransformInPlace(Y, alpha);
  return Y;
}

EMK::EMK(EMKParams params) : params_(std::move(params)) {
  if (!(params_.gamma > 0) || !std::isfinite(params_.gamma))
    throw std::invalid_argument("EMKParams: gamma must be > 0, got " +
                                std::to_string(params_.gamma) +
                                " (package values in kdes/pooling/emk_defaults.h)");
  if (!(params_.ridge >= 0)) throw std::invalid_argument("EMKParams: ridge must be >= 0");
  if (params_.pyramid_levels.empty())
    throw std::invalid_argument("EMKParams: pyramid_levels is empty");
  for (int p : params_.pyramid_levels)
    if (p < 1)
      throw std::invalid_argument("EMKParams: pyramid level " + std::to_string(p) + " is not >= 1");
}

int EMK::numCells() const {
  int c = 0;
  for (int p : params_.pyramid_levels) c += p * p;
  return c;
}

std::vector<double> EMK::levelWeights(const std::vector<int>& levels) {
  std::vector<double> w;
  double sum = 0;
  for (int p : levels) {
    w.push_back(1.0 / (static_cast<double>(p) * p));
    sum += w.back();
  }
  for (double& v : w) v /= sum;
  return w;
}

int EMK::cellIndex(double x, double y, int width, int height, int p) {
  // The package's rule (cksvd_emk: ceil(x / (W / p)) on its 1-based position x = v + 1):
  // 0-based bin ceil((v + 1) p / extent) - 1, so bin k holds v + 1 in (k extent / p,
  // (k + 1) extent / p]. Out-of-range bins are clamped (the package would give bin p at
  // the far edge; see emk.h).
  auto bin = [p](double v, int extent) {
    const double b = std::ceil((v + 1.0) * p / extent) - 1.0;
    if (!(b > 0)) return 0;  // before the start (and NaN-free: positions are checked by the caller)
    return b >= p ? p - 1 : static_cast<int>(b);
  };
  return bin(y, height) * p + bin(x, width);
}

void EMK::fit(const Eigen::MatrixXf& words) {
  if (words.cols() == 0 || words.rows() == 0)
    throw std::invalid_argument("EMK::fit: no words (empty codebook)");
  if (!words.allFinite()) throw std::invalid_argument("EMK::fit: the words contain NaN or Inf");
  EMKModel m;
  m.words = words;
  m.G = emkProjection(words, params_.gamma, params_.ridge).cast<float>();
  m.gamma = params_.gamma;
  m.ridge = params_.ridge;
  setModel(std::move(m));
}

void EMK::setModel(EMKModel model) {
  const auto K = model.words.cols();
  if (K == 0) throw std::invalid_argument("EMK::setModel: the model has no words");
  if (model.G.rows() != K || model.G.cols() != K)
    throw std::invalid_argument("EMK::setModel: G is " + std::to_string(model.G.rows()) + " x " +
                                std::to_string(model.G.cols()) + " for " + std::to_string(K) +
                                " words");
  auto close = [](double a, double b) {
    return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b));
  };
  if (!close(model.gamma, params_.gamma) || !close(model.ridge, params_.ridge))
    throw std::invalid_argument(
        "EMK::setModel: the model was computed with gamma " + std::to_string(model.gamma) +
        ", ridge " + std::to_string(model.ridge) + " but the configuration says gamma " +
        std::to_string(params_.gamma) + ", ridge " + std::to_string(params_.ridge));
  model_ = std::move(model);
  words_d_ = model_.words.cast<double>();
  G_d_ = model_.G.cast<double>();
  word_sqnorms_d_ = words_d_.colwise().squaredNorm().transpose();
}

const EMKModel& EMK::model() const {
  if (!isFitted()) throw std::logic_error("EMK: not fitted (call fit() or setModel())");
  return model_;
}

Eigen::MatrixXf EMK::wordKernels(const Eigen::MatrixXf& X) const {
  const EMKModel& m = model();
  if (X.rows() != m.words.rows())
    throw std::invalid_argument("EMK: descriptors have dimension " + std::to_string(X.rows()) +
                                ", the codebook " + std::to_string(m.words.rows()));
  Eigen::MatrixXf k(m.words.cols(), X.cols());
  // ||x - b||^2 = ||x||^2 + ||b||^2 - 2 x.b in double, clamped at 0 against rounding.
  wordKernelsInto(words_d_, word_sqnorms_d_, X.data(), X.cols(), static_cast<float>(params_.gamma),
                  k.data(), nullptr);
  return k;
}

Eigen::VectorXf EMK::pool(const LocalDescriptors& d) const {
  const EMKModel& m = model();
  const Eigen::Index K = m.words.cols();
  Eigen::VectorXf feature = Eigen::VectorXf::Zero(featureDim());
  if (d.values.cols() != d.positions.cols())
    throw std::invalid_argument("EMK::pool: " + std::to_string(d.values.cols()) +
                                " descriptors but " + std::to_string(d.positions.cols()) +
                                " positions");
  if (d.values.rows() != m.words.rows() && d.size() > 0)
    throw std::invalid_argument("EMK::pool: descriptors have dimension " + std::to_string(d.dim()) +
                                ", the codebook " + std::to_string(m.words.rows()));
  // Usable descriptors: finite values and positions.
  std::vector<Eigen::Index> use;
  use.reserve(static_cast<std::size_t>(d.size()));
  for (Eigen::Index j = 0; j < d.values.cols(); ++j)
    if (d.values.col(j).allFinite() && d.positions.col(j).allFinite()) use.push_back(j);
  if (use.empty()) return feature;
  if (d.image_width <= 0 || d.image_height <= 0)
    throw std::invalid_argument("EMK::pool: image size " + std::to_string(d.image_width) + " x " +
                                std::to_string(d.image_height) + " is not positive");
  const Eigen::Index n = static_cast<Eigen::Index>(use.size());
  const Eigen::Index dim = m.words.rows();
  // The usable columns, gathered only when some are dropped.
  Eigen::MatrixXf gathered;
  const float* X = d.values.data();
  if (n != d.values.cols()) {
    gathered.resize(dim, n);
    for (Eigen::Index j = 0; j < n; ++j) gathered.col(j) = d.values.col(use[j]);
    X = gathered.data();
  }
  // Word kernels (K x n) and, for the strongest-per-word step, each descriptor's best word
  // (first maximum) and its kernel value.
  Eigen::MatrixXf kz(K, n);
  std::vector<int> best_word(static_cast<std::size_t>(n));
  wordKernelsInto(words_d_, word_sqnorms_d_, X, n, static_cast<float>(params_.gamma), kz.data(),
                  best_word.data());
  std::vector<float> best_value;
  if (params_.strongest_per_word) {
    best_value.resize(static_cast<std::size_t>(n));
    for (Eigen::Index j = 0; j < n; ++j) best_value[j] = kz(best_word[j], j);
  }

  // Averaging weights, one per descriptor and level: weight[l * n + j] = w_l / (number of
  // descriptors cell[l * n + j] averages over), or 0 when the descriptor is not kept.
  const std::size_t levels = params_.pyramid_levels.size();
  const std::vector<double> w = levelWeights(params_.pyramid_levels);
  std::vector<int> cell(levels * static_cast<std::size_t>(n));
  std::vector<float> weight(levels * static_cast<std::size_t>(n), 0.f);
  std::vector<int> keeper(static_cast<std::size_t>(K),
                          -1);  // per word: the kept descriptor of the cell
  int first_cell = 0;
  for (std::size_t l = 0; l < levels; ++l) {
    const int p = params_.pyramid_levels[l];
    int* cell_of = cell.data() + l * n;
    float* wt = weight.data() + l * n;
    for (Eigen::Index j = 0; j < n; ++j)
      cell_of[j] = first_cell + cellIndex(d.positions(0, use[j]), d.positions(1, use[j]),
                                          d.image_width, d.image_height, p);
    if (!params_.strongest_per_word) {
      std::vector<int> count(static_cast<std::size_t>(p * p), 0);
      for (Eigen::Index j = 0; j < n; ++j) ++count[cell_of[j] - first_cell];
      for (Eigen::Index j = 0; j < n; ++j)
        wt[j] = static_cast<float>(w[l] / count[cell_of[j] - first_cell]);
    } else {
      // Members of each cell in descriptor order.
      std::vector<std::vector<int>> members(static_cast<std::size_t>(p * p));
      for (Eigen::Index j = 0; j < n; ++j)
        members[cell_of[j] - first_cell].push_back(static_cast<int>(j));
      for (int c = 0; c < p * p; ++c) {
        std::vector<int> kept;
        for (int j : members[c]) {
          int& kw = keeper[best_word[j]];
          if (kw < 0) {
            kw = j;
            kept.push_back(best_word[j]);
          } else if (best_value[j] > best_value[kw]) {
            kw = j;  // strictly stronger; ties keep the earlier descriptor
          }
        }
        const float inv = kept.empty() ? 0.f : static_cast<float>(w[l] / kept.size());
        for (int word : kept) {
          wt[keeper[word]] = inv;
          keeper[word] = -1;
        }
      }
    }
    first_cell += p * p;
  }

  // Weighted cell means of the word kernels (cell c = column c of a K x cells matrix),
  // then F = G * means (upper triangular BLAS product), both in double: G's entries are
  // near 1000 and its product cancels to O(1) (emk.h, Precision).
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(K, numCells());
  for (Eigen::Index j = 0; j < n; ++j)
    for (std::size_t l = 0; l < levels; ++l) {
      const float a = weight[l * n + j];
      if (a != 0.f) F.col(cell[l * n + j]).noalias() += static_cast<double>(a) * kz.col(j).cast<double>();
    }
  useSingleThreadedBlas();
  cblas_dtrmm(CblasColMajor, CblasLeft, CblasUpper, CblasNoTrans, CblasNonUnit, static_cast<int>(K), numCells(), 1.0,
              G_d_.data(), static_cast<int>(K), F.data(), static_cast<int>(K));
  feature = Eigen::Map<const Eigen::VectorXd>(F.data(), F.size()).cast<float>();
  return feature;
}

Eigen::MatrixXf EMK::poolMany(const std::vector<LocalDescriptors>& frames, int num_threads) const {
  Eigen::MatrixXf out(featureDim(), static_cast<Eigen::Index>(frames.size()));
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();
  std::string error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long i = 0; i < static_cast<long>(frames.size()); ++i) {
    try {
      out.col(i) = pool(frames[static_cast<std::size_t>(i)]);
    } catch (const std::exception& e) {
#pragma omp critical(kdes_emk_pool_many)
      if (error.empty()) error = "frame " + std::to_string(i) + ": " + e.what();
    }
  }
  if (!error.empty()) throw std::invalid_argument("EMK::poolMany: " + error);
  return out;
}

}  // namespace kdes::pooling
