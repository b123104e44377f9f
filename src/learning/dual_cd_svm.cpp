// Dual coordinate descent for L2-regularised linear SVMs on float32 columns in place
// (see dual_cd_svm.h).
#include "kdes/learning/dual_cd_svm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <omp.h>

#include "kdes/core/dense_dot.h"
#include "kdes/core/sampling.h"

namespace kdes::learning {

GlibcRand::GlibcRand(unsigned seed) {
  if (seed == 0) seed = 1;
  long word = static_cast<std::int32_t>(seed);
  state_[0] = static_cast<std::int32_t>(word);
  for (int i = 1; i < 31; ++i) {  // state[i] = 16807 state[i-1] mod (2^31 - 1), Schrage's way
    const long hi = word / 127773, lo = word % 127773;
    word = 16807 * lo - 2836 * hi;
    if (word < 0) word += 2147483647;
    state_[i] = static_cast<std::int32_t>(word);
  }
  for (int k = 0; k < 310; ++k) (*this)();
}

int GlibcRand::operator()() {
  const std::uint32_t v = static_cast<std::uint32_t>(state_[f_]) + static_cast<std::uint32_t>(state_[r_]);
  state_[f_] = static_cast<std::int32_t>(v);
  f_ = f_ + 1 == 31 ? 0 : f_ + 1;
  r_ = r_ + 1 == 31 ? 0 : r_ + 1;
  return static_cast<int>(v >> 1);
}

namespace {

// The shuffle's draw in [0, n): liblinear's rand() % n, or the seeded generator's.
struct CRandDraw {
  GlibcRand& rng;
  int operator()(int n) { return rng() % n; }
};
struct SeededDraw {
  core::SeededRng rng;
  int operator()(int n) { return static_cast<int>(rng.below(static_cast<std::uint64_t>(n))); }
};

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  std::vector<const float*> x;  ///< sample i's features (dim floats)
  std::vector<double> sqnorm;   ///< ||x_i||^2 (+ bias^2)
  std::size_t dim = 0;
  double bias = -1;
};

inline double dot(const Problem& p, std::size_t i, const double* w) {
  double s = core::dotFloatDouble(p.x[i], w, p.dim);
  if (p.bias >= 0) s += w[p.dim] * p.bias;
  return s;
}

inline void axpy(const Problem& p, std::size_t i, double a, double* w) {
  core::axpyFloatDouble(a, p.x[i], w, p.dim);
  if (p.bias >= 0) w[p.dim] += a * p.bias;
}

// One binary problem; ys[i] = +1 or -1; w (dim (+1)) is zeroed and receives the solution.
template <typename Draw>
DualCDStats solveBinary(const Problem& p, const std::vector<signed char>& ys, const DualCDParams& prm, Draw&& draw,
                        double* w, std::size_t w_size) {
  const int l = static_cast<int>(ys.size());
  const double diag = prm.hinge ? 0.0 : 0.5 / prm.C;
  const double upper = prm.hinge ? prm.C : kInf;
  std::vector<double> alpha(static_cast<std::size_t>(l), 0.0), QD(static_cast<std::size_t>(l));
  std::vector<int> index(static_cast<std::size_t>(l));
  std::fill(w, w + w_size, 0.0);
  for (int i = 0; i < l; ++i) {
    QD[i] = diag + p.sqnorm[i];
    index[i] = i;
  }
  int active = l, iter = 0;
  double pg_max_old = kInf, pg_min_old = -kInf;
  while (iter < prm.max_iter) {
    double pg_max_new = -kInf, pg_min_new = kInf;
    for (int i = 0; i < active; ++i) {
      const int j = i + draw(active - i);
      std::swap(index[i], index[j]);
    }
    for (int s = 0; s < active; ++s) {
      const int i = index[s];
      const double yi = ys[i];
      const double G = yi * dot(p, static_cast<std::size_t>(i), w) - 1 + alpha[i] * diag;
      double PG = 0;
      if (alpha[i] == 0) {
        if (G > pg_max_old) {  // stays at the lower bound: shrink
          --active;
          std::swap(index[s], index[active]);
          --s;
          continue;
        }
        if (G < 0) PG = G;
      } else if (alpha[i] == upper) {
        if (G < pg_min_old) {  // stays at the upper bound: shrink
          --active;
          std::swap(index[s], index[active]);
          --s;
          continue;
        }
        if (G > 0) PG = G;
      } else {
        PG = G;
      }
      pg_max_new = std::max(pg_max_new, PG);
      pg_min_new = std::min(pg_min_new, PG);
      if (std::fabs(PG) > 1.0e-12) {
        const double old = alpha[i];
        alpha[i] = std::min(std::max(alpha[i] - G / QD[i], 0.0), upper);
        axpy(p, static_cast<std::size_t>(i), (alpha[i] - old) * yi, w);
      }
    }
    ++iter;
    if (pg_max_new - pg_min_new <= prm.eps) {
      if (active == l) break;
      active = l;  // shrunk samples come back for a final check
      pg_max_old = kInf;
      pg_min_old = -kInf;
      continue;
    }
    pg_max_old = pg_max_new <= 0 ? kInf : pg_max_new;
    pg_min_old = pg_min_new >= 0 ? -kInf : pg_min_new;
  }
  DualCDStats st;
  st.iterations = iter;
  st.converged = iter < prm.max_iter;
  double v = 0;
  for (std::size_t k = 0; k < w_size; ++k) v += w[k] * w[k];
  for (int i = 0; i < l; ++i) {
    v += alpha[i] * (alpha[i] * diag - 2);
    st.support_vectors += alpha[i] > 0;
  }
  st.objective = v / 2;
  return st;
}

}  // namespace

Eigen::MatrixXd trainDualCD(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns,
                            const std::vector<int>& y, int K, const DualCDParams& prm,
                            std::vector<DualCDStats>* stats) {
  if (!(prm.C > 0)) throw std::invalid_argument("trainDualCD: C must be > 0");
  if (!(prm.eps > 0)) throw std::invalid_argument("trainDualCD: eps must be > 0");
  if (prm.max_iter < 1) throw std::invalid_argument("trainDualCD: max_iter must be >= 1");
  if (K < 2) throw std::invalid_argument("trainDualCD: need at least two classes");
  if (columns.size() != y.size() || columns.empty())
    throw std::invalid_argument("trainDualCD: " + std::to_string(columns.size()) + " samples but " +
                                std::to_string(y.size()) + " labels");
  // Sample order: liblinear's train() groups the samples by class (label order, stable).
  std::vector<std::size_t> order(columns.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (prm.order == DualCDOrder::Liblinear)
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return y[a] < y[b]; });
  Problem p;
  p.dim = static_cast<std::size_t>(X.rows());
  p.bias = prm.bias;
  p.x.resize(columns.size());
  p.sqnorm.resize(columns.size());
  for (std::size_t k = 0; k < columns.size(); ++k) {
    const std::size_t i = order[k];
    if (columns[i] < 0 || columns[i] >= X.cols())
      throw std::invalid_argument("trainDualCD: column " + std::to_string(columns[i]) + " is outside the " +
                                  std::to_string(X.cols()) + " columns");
    if (y[i] < 0 || y[i] >= K)
      throw std::invalid_argument("trainDualCD: class " + std::to_string(y[i]) + " is outside [0, " +
                                  std::to_string(K) + ")");
    p.x[k] = X.data() + columns[i] * X.rows();
  }
  const int threads = prm.threads > 0 ? prm.threads : omp_get_max_threads();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long i = 0; i < static_cast<long>(columns.size()); ++i) {
    p.sqnorm[i] = core::squaredNormFloat(p.x[i], p.dim) + (prm.bias >= 0 ? prm.bias * prm.bias : 0.0);
  }
  const int nr_w = K == 2 ? 1 : K;
  const auto w_size = static_cast<Eigen::Index>(p.dim) + (prm.bias >= 0 ? 1 : 0);
  Eigen::MatrixXd W(w_size, nr_w);
  std::vector<DualCDStats> st(static_cast<std::size_t>(nr_w));
  auto signs = [&](int c) {
    std::vector<signed char> ys(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) ys[k] = y[order[k]] == c ? 1 : -1;
    return ys;
  };
  if (prm.order == DualCDOrder::Liblinear) {
    GlibcRand rng(static_cast<unsigned>(prm.seed));  // one stream through the classes in turn
    for (int c = 0; c < nr_w; ++c)
      st[c] = solveBinary(p, signs(c), prm, CRandDraw{rng}, W.col(c).data(), static_cast<std::size_t>(w_size));
  } else {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (int c = 0; c < nr_w; ++c)
      st[c] = solveBinary(p, signs(c), prm, SeededDraw{core::SeededRng(core::deriveSeed(prm.seed, static_cast<std::uint64_t>(c)))},
                          W.col(c).data(), static_cast<std::size_t>(w_size));
  }
  if (stats) *stats = std::move(st);
  return W;
}

}  // namespace kdes::learning
