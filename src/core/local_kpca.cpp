#include "kdes/core/local_kpca.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

namespace kdes::core {

namespace {

void writeSorted(Eigen::VectorXd ev, int n, const LocalKpcaOptions& o, float* out) {
  std::sort(ev.data(), ev.data() + ev.size(), [](double a, double b) { return a > b; });
  const double scale = o.divide_by_count && n > 0 ? 1.0 / n : 1.0;
  for (int i = 0; i < o.num_eigenvalues; ++i)
    out[i] = i < ev.size() ? static_cast<float>(std::max(0.0, ev[i]) * scale) : 0.f;
}

Eigen::Matrix3Xd centred(const Eigen::Matrix3Xd& P) {
  if (P.cols() == 0) return P;
  return P.colwise() - P.rowwise().mean();
}

// Moment layout: mu[kbase[k] + pairIndex(i, j)], pairs (i, j) ordered by total degree
// i + j (then i descending), so the pairs allowed with z exponent k (i + j <= D2 - k) are
// a prefix of length C(D2 - k + 2, 2). A point adds t_ij z^k, t_ij = (g^2 x^i) y^j, to
// each prefix: long contiguous runs (vectorise), and each moment is still the same
// product summed over the points in order (bit-identical to a per-moment loop).
int pairIndex(int i, int j) {
  const int d = i + j;
  return d * (d + 1) / 2 + (d - i);
}

__attribute__((target_clones("avx2", "default"))) void accumulateMoments(const Eigen::Matrix3Xd& S, double gamma,
                                                                         int D2, const int* kbase, double* mu) {
  const int n_pairs = (D2 + 1) * (D2 + 2) / 2;
  // t is zero padded to a multiple of 4 and each row of mu has room for its length rounded
  // up to 4 (kbase), so the runs below have no remainder; the padding is never read.
  std::vector<double> buf(3 * static_cast<std::size_t>(D2 + 1) + static_cast<std::size_t>(n_pairs + 3), 0.0);
  double* px = buf.data();
  double* py = px + D2 + 1;
  double* pz = py + D2 + 1;
  double* t = pz + D2 + 1;
  const int n = static_cast<int>(S.cols());
  for (int a = 0; a < n; ++a) {
    const double g2 = std::exp(-2.0 * gamma * S.col(a).squaredNorm());
    px[0] = py[0] = pz[0] = 1.0;
    for (int q = 1; q <= D2; ++q) {
      px[q] = px[q - 1] * S(0, a);
      py[q] = py[q - 1] * S(1, a);
      pz[q] = pz[q - 1] * S(2, a);
    }
    int idx = 0;
    for (int d = 0; d <= D2; ++d)
      for (int i = d; i >= 0; --i) t[idx++] = g2 * px[i] * py[d - i];
    for (int k = 0; k <= D2; ++k) {
      const int len = ((D2 - k + 1) * (D2 - k + 2) / 2 + 3) & ~3;
      const double zk = pz[k];
      double* row = mu + kbase[k];
      for (int q = 0; q < len; ++q) row[q] += t[q] * zk;
    }
  }
}

}  // namespace

void localKernelEigenvaluesExact(const Eigen::Matrix3Xd& points, double gamma, const LocalKpcaOptions& o,
                                 float* out) {
  const int n = static_cast<int>(points.cols());
  if (n == 0) {
    std::fill(out, out + o.num_eigenvalues, 0.f);
    return;
  }
  Eigen::MatrixXd K(n, n);
  for (int a = 0; a < n; ++a) {
    K(a, a) = 1.0;
    for (int b = a + 1; b < n; ++b) K(a, b) = K(b, a) = std::exp(-gamma * (points.col(a) - points.col(b)).squaredNorm());
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K, Eigen::EigenvaluesOnly);
  writeSorted(es.eigenvalues(), n, o, out);
}

int localKernelEigenvalues(const Eigen::Matrix3Xd& points, double gamma, const LocalKpcaOptions& o, float* out) {
  const int n = static_cast<int>(points.cols());
  if (n == 0) {
    std::fill(out, out + o.num_eigenvalues, 0.f);
    return 0;
  }
  const Eigen::Matrix3Xd S = centred(points);
  const double r2 = S.colwise().squaredNorm().maxCoeff();
  const double c = 2.0 * gamma * r2;
  // Smallest D with e^c c^(D+1) / (D+1)! < tolerance.
  int D = 0;
  double term = c;  // c^(D+1) / (D+1)!
  while (std::exp(c) * term >= o.tolerance && D <= o.max_degree) {
    ++D;
    term *= c / (D + 1);
  }
  // The exact solver is also cheaper when n is no bigger than the feature count.
  const int m = (D + 1) * (D + 2) * (D + 3) / 6;
  if (D > o.max_degree || m >= n) {
    localKernelEigenvaluesExact(points, gamma, o, out);
    return -1;
  }
  // Monomial exponents (i, j, k), total degree <= D, and their weights (2 gamma)^|a| / a!.
  std::vector<int> ei, ej, ek;
  std::vector<double> w;
  std::vector<double> fact(D + 1, 1.0);
  for (int q = 1; q <= D; ++q) fact[q] = fact[q - 1] * q;
  ei.reserve(m), ej.reserve(m), ek.reserve(m), w.reserve(m);
  for (int deg = 0; deg <= D; ++deg) {
    const double scale = std::pow(2.0 * gamma, deg);  // once per degree (same value)
    for (int i = deg; i >= 0; --i)
      for (int j = deg - i; j >= 0; --j) {
        const int k = deg - i - j;
        ei.push_back(i);
        ej.push_back(j);
        ek.push_back(k);
        w.push_back(std::sqrt(scale / (fact[i] * fact[j] * fact[k])));
      }
  }
  // G = Phi^T Phi with Phi(a, f) = g_a w_f s_a^alpha_f, g_a = exp(-gamma |s_a|^2): entry
  // (f, f') = w_f w_f' mu(alpha_f + alpha_f'), from the g^2-weighted moments mu of total
  // degree <= 2D (n x C(2D + 3, 3) work instead of n x m^2; layout above).
  const int D2 = 2 * D;
  std::vector<int> kbase(D2 + 2, 0);
  for (int k = 0; k <= D2; ++k) kbase[k + 1] = kbase[k] + (((D2 - k + 1) * (D2 - k + 2) / 2 + 3) & ~3);
  std::vector<double> mu(kbase[D2 + 1], 0.0);
  accumulateMoments(S, gamma, D2, kbase.data(), mu.data());
  auto moment = [&](int i, int j, int k) { return mu[kbase[k] + pairIndex(i, j)]; };
  Eigen::MatrixXd G(m, m);
  for (int f = 0; f < m; ++f)
    for (int h = 0; h <= f; ++h) G(f, h) = w[f] * w[h] * moment(ei[f] + ei[h], ej[f] + ej[h], ek[f] + ek[h]);
  // The solver reads only the lower triangle.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G, Eigen::EigenvaluesOnly);
  writeSorted(es.eigenvalues(), n, o, out);
  return D;
}

}  // namespace kdes::core
