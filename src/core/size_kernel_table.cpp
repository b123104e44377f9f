#include "kdes/core/size_kernel_table.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "simd.h"

namespace kdes::core {

namespace {

// out[k] += sum_m w[m] table[m][k] over the touched node range; the inner loop over k is
// a plain axpy, vectorised (AVX2 clone where available, identical results either way
// because no sum is reassociated).
KDES_CLONES_AVX2 void weightedRows(const float* table, int dim,
                                                                    const double* w, int m0, int m1,
                                                                    double* acc) {
  for (int m = m0; m < m1; ++m) {
    const double wm = w[m];
    if (wm == 0.0) continue;
    const float* row = table + static_cast<std::size_t>(m) * dim;
    for (int k = 0; k < dim; ++k) acc[k] += wm * static_cast<double>(row[k]);
  }
}

}  // namespace

SizeKernelTable::SizeKernelTable(const Eigen::VectorXd& basis, double gamma, const Eigen::MatrixXd& projection,
                                 double step)
    : dim_(static_cast<int>(projection.rows())), step_(step), gamma_(gamma), basis_(basis), projection_(projection) {
  if (basis.size() == 0 || projection.cols() != basis.size())
    throw std::invalid_argument("SizeKernelTable: projection must have one column per basis distance");
  if (!(gamma > 0) || !(step > 0)) throw std::invalid_argument("SizeKernelTable: gamma and step must be positive");
  d_end_ = basis.maxCoeff() + std::sqrt(-std::log(1e-12) / gamma);
  // Nodes m = -1 .. M + 2 so that any d < d_end_ has its 4-node stencil inside the table.
  const int M = static_cast<int>(std::ceil(d_end_ / step_)) + 1;
  nodes_ = M + 3;
  table_.assign(static_cast<std::size_t>(nodes_) * dim_, 0.f);
  Eigen::VectorXd k(basis.size());
  for (int s = 0; s < nodes_; ++s) {
    const double d = (s - 1) * step_;
    for (Eigen::Index j = 0; j < basis.size(); ++j) k[j] = std::exp(-gamma_ * (d - basis[j]) * (d - basis[j]));
    const Eigen::VectorXd g = projection_ * k;
    for (int c = 0; c < dim_; ++c) table_[static_cast<std::size_t>(s) * dim_ + c] = static_cast<float>(g[c]);
  }
}

void SizeKernelTable::accumulate(const float* d, int n, float* out, Workspace& ws) const {
  if (ws.weights.size() != static_cast<std::size_t>(nodes_)) ws.weights.assign(nodes_, 0.0);
  double* w = ws.weights.data();
  int lo = nodes_, hi = 0;
  const double inv_h = 1.0 / step_;
  for (int p = 0; p < n; ++p) {
    const double x = d[p];
    if (!(x < d_end_)) continue;  // every kernel value < 1e-12 there: contributes nothing
    const double q = x * inv_h;
    const int m = static_cast<int>(q);  // x >= 0
    const double t = q - m;
    // Cubic Lagrange weights of nodes m-1, m, m+1, m+2 at fraction t.
    const double tm1 = t - 1.0, tm2 = t - 2.0, tp1 = t + 1.0;
    const int s = m;  // storage index of node m-1
    w[s] += -t * tm1 * tm2 * (1.0 / 6.0);
    w[s + 1] += tp1 * tm1 * tm2 * 0.5;
    w[s + 2] += -tp1 * t * tm2 * 0.5;
    w[s + 3] += tp1 * t * tm1 * (1.0 / 6.0);
    lo = std::min(lo, s);
    hi = std::max(hi, s + 4);
  }
  ws.acc.assign(dim_, 0.0);
  double* acc = ws.acc.data();
  if (hi > lo) {
    weightedRows(table_.data(), dim_, w, lo, hi, acc);
    std::fill(w + lo, w + hi, 0.0);
  }
  const double inv_n = 1.0 / n;
  for (int k = 0; k < dim_; ++k) out[k] = static_cast<float>(acc[k] * inv_n);
}

void SizeKernelTable::exact(const float* d, int n, float* out) const {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(basis_.size());
  for (int p = 0; p < n; ++p)
    for (Eigen::Index j = 0; j < basis_.size(); ++j) {
      const double e = d[p] - basis_[j];
      r[j] += std::exp(-gamma_ * e * e);
    }
  r /= n;
  const Eigen::VectorXd f = projection_ * r;
  for (int k = 0; k < dim_; ++k) out[k] = static_cast<float>(f[k]);
}

}  // namespace kdes::core
