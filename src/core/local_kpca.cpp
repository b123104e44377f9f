#include "kdes/core/local_kpca.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "simd.h"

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

KDES_CLONES_AVX2 void accumulateMoments(const Eigen::Matrix3Xd& S, double gamma,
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

// Eigenvalues of the symmetric tridiagonal matrix (diagonal a, subdiagonal b; both are
// overwritten, the eigenvalues left in a, unsorted) by implicit QR steps with Wilkinson
// shifts, deflating an off-diagonal entry once it is below kDeflation * ||T||_inf.
// Eigen's solver deflates relative to the neighbouring diagonal entries instead, so each
// of the many tiny eigenvalues of a moment matrix (they fall geometrically with the
// degree) converges to full relative precision: 30 % of KPCAShape's time went there.
// Zeroing an entry moves each eigenvalue by at most its size (Weyl), so the eigenvalues of
// K / n move by at most m * kDeflation * ||G|| / n <= 84e-10 (||G|| <= trace G <= n):
// 100x below the series tolerance (1e-6) the fast path already accepts.
// Returns false if a block failed to converge.
constexpr double kDeflation = 1e-10;

bool tridiagonalEigenvalues(double* a, double* b, int n) {
  if (n <= 1) return true;
  double norm = 0.0;
  for (int i = 0; i < n; ++i) {
    const double row = std::fabs(a[i]) + (i > 0 ? std::fabs(b[i - 1]) : 0.0) + (i + 1 < n ? std::fabs(b[i]) : 0.0);
    norm = std::max(norm, row);
  }
  const double tol = kDeflation * norm;
  int h = n - 1;
  int iterations = 0;
  while (h > 0) {
    if (std::fabs(b[h - 1]) <= tol) {  // a[h] has converged
      --h;
      continue;
    }
    int l = h - 1;
    while (l > 0 && std::fabs(b[l - 1]) > tol) --l;
    if (++iterations > 30 * n) return false;
    // Wilkinson shift from the trailing 2 x 2 block of the unreduced block [l, h].
    const double dd = 0.5 * (a[h - 1] - a[h]);
    const double e = b[h - 1];
    const double mu = a[h] - e * e / (dd + std::copysign(std::sqrt(dd * dd + e * e), dd));
    double x = a[l] - mu, z = b[l];
    for (int k = l; k < h; ++k) {
      // Rotation (c, s) in the plane (k, k + 1) taking (x, z) to (r, 0): for k > l it
      // removes the bulge at (k + 1, k - 1) left by the previous rotation.
      const double r = std::sqrt(x * x + z * z);  // no overflow: |entries| <= n
      const double c = r > 0.0 ? x / r : 1.0, s = r > 0.0 ? z / r : 0.0;
      if (k > l) b[k - 1] = r;
      const double ap = a[k], aq = a[k + 1], bk = b[k];
      a[k] = c * c * ap + 2.0 * c * s * bk + s * s * aq;
      a[k + 1] = s * s * ap - 2.0 * c * s * bk + c * c * aq;
      b[k] = (c * c - s * s) * bk + c * s * (aq - ap);
      if (k + 1 < h) {
        x = b[k];
        z = s * b[k + 1];  // the new bulge at (k + 2, k)
        b[k + 1] *= c;
      }
    }
  }
  return true;
}

}  // namespace

Eigen::VectorXd symmetricEigenvaluesAbsolute(const Eigen::MatrixXd& G) {
  // Householder tridiagonalisation (Eigen; reads the lower triangle), then the QR above;
  // Eigen's solver if a block does not converge.
  Eigen::Tridiagonalization<Eigen::MatrixXd> tri(G);
  Eigen::VectorXd a = tri.diagonal();
  Eigen::VectorXd b = tri.subDiagonal();
  if (tridiagonalEigenvalues(a.data(), b.data(), static_cast<int>(a.size()))) return a;
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(G, Eigen::EigenvaluesOnly).eigenvalues();
}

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
  // The solvers read only the lower triangle.
  writeSorted(symmetricEigenvaluesAbsolute(G), n, o, out);
  return D;
}

}  // namespace kdes::core
