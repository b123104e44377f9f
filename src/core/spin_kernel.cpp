#include "kdes/core/spin_kernel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "kdes/core/basis.h"
#include "kdes/core/kernels.h"

#include <Eigen/Eigenvalues>

#include "simd.h"

namespace kdes::core {

namespace {

using simd::expNonPositive;

// row[p] = expNonPositive(-g * (v[p] - c)^2), p < n. The AVX2 version performs the same
// float operations in the same order (no FMA), so both give identical values.
void gaussRowScalar(const float* v, float c, float g, int n, float* row) {
  for (int p = 0; p < n; ++p) {
    const float d = v[p] - c;
    row[p] = expNonPositive(-g * d * d);
  }
}

#ifdef KDES_SIMD_X86
KDES_TARGET_AVX2 void gaussRowAvx2(const float* v, float c, float g, int n, float* row) {
  const __m256 vc = _mm256_set1_ps(c), vng = _mm256_set1_ps(-g);
  int p = 0;
  for (; p + 8 <= n; p += 8) {
    const __m256 d = _mm256_sub_ps(_mm256_loadu_ps(v + p), vc);
    _mm256_storeu_ps(row + p, simd::expNonPositive8(_mm256_mul_ps(_mm256_mul_ps(vng, d), d)));
  }
  gaussRowScalar(v + p, c, g, n - p, row + p);
}
#endif

void gaussRow(const float* v, float c, float g, int n, float* row) {
#ifdef KDES_SIMD_X86
  if (simd::haveAvx2()) {
    gaussRowAvx2(v, c, g, n, row);
    return;
  }
#endif
  gaussRowScalar(v, c, g, n, row);
}

KDES_CLONES_AVX2 void kernelRows(
    const float* sb, const float* cb, const float* eta, const float* zeta, int n, const float* sin_t,
    const float* cos_t, int na, float ga, const float* xs, int nx, const float* ys, int ny, float gs, float* a,
    float* s) {
  for (int p = 0; p < n; ++p) {
    float* ap = a + static_cast<std::size_t>(p) * na;
    for (int t = 0; t < na; ++t) {
      const float ds = sb[p] - sin_t[t], dc = cb[p] - cos_t[t];
      ap[t] = expNonPositive(-ga * (ds * ds + dc * dc));
    }
    float ex[64], ez[64];
    for (int i = 0; i < nx; ++i) {
      const float d = eta[p] - xs[i];
      ex[i] = expNonPositive(-gs * d * d);
    }
    for (int j = 0; j < ny; ++j) {
      const float d = zeta[p] - ys[j];
      ez[j] = expNonPositive(-gs * d * d);
    }
    float* sp = s + static_cast<std::size_t>(p) * nx * ny;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) sp[i + nx * j] = ex[i] * ez[j];
  }
}

// map[j * na + i] += sum_p a[p][i] s[p][j]
KDES_CLONES_AVX2 void outerSum(const float* a, const float* s, int n, int na,
                                                                int ns, float* map) {
  for (int p = 0; p < n; ++p) {
    const float* ap = a + static_cast<std::size_t>(p) * na;
    const float* sp = s + static_cast<std::size_t>(p) * ns;
    for (int j = 0; j < ns; ++j) {
      const float sj = sp[j];
      float* mj = map + static_cast<std::size_t>(j) * na;
      for (int i = 0; i < na; ++i) mj[i] += sj * ap[i];
    }
  }
}

// out[k] = sum_m map[m] Et[m][k]
KDES_CLONES_AVX2 void project(const float* Et, const float* map, int m_size,
                                                               int dim, float* out) {
  for (int k = 0; k < dim; ++k) out[k] = 0.f;
  for (int m = 0; m < m_size; ++m) {
    const float v = map[m];
    const float* row = Et + static_cast<std::size_t>(m) * dim;
    for (int k = 0; k < dim; ++k) out[k] += v * row[k];
  }
}

}  // namespace

SpinAttribute spinAttribute(const Eigen::Vector3d& p0, const Eigen::Vector3d& n0, const Eigen::Vector3d& p,
                            const Eigen::Vector3d& n) {
  const Eigen::Vector3d d = p - p0;
  const double eta = n0.dot(d);
  const double zeta = std::sqrt(std::max(0.0, d.squaredNorm() - eta * eta));
  const double len = n.norm();
  double c = len > 0 ? n0.dot(n) / len : 0.0;
  c = std::min(1.0, std::max(-1.0, c));
  return {static_cast<float>(std::sqrt(1.0 - c * c)), static_cast<float>(c), static_cast<float>(eta),
          static_cast<float>(zeta)};
}

namespace {

// One point of spinAttributes, the operations of spinAttribute in its order (Eigen's
// 3-vector dot and squaredNorm sum as (a0 b0 + a1 b1) + a2 b2).
inline void attributeScalar(const double* p0, const double* n0, double px, double py, double pz, double nx,
                            double ny, double nz, float* sb, float* cb, float* eta_out, float* zeta_out) {
  const double dx = px - p0[0], dy = py - p0[1], dz = pz - p0[2];
  const double eta = (n0[0] * dx + n0[1] * dy) + n0[2] * dz;
  const double sq = (dx * dx + dy * dy) + dz * dz;
  const double zeta = std::sqrt(std::max(0.0, sq - eta * eta));
  const double len = std::sqrt((nx * nx + ny * ny) + nz * nz);
  double c = len > 0 ? ((n0[0] * nx + n0[1] * ny) + n0[2] * nz) / len : 0.0;
  c = std::min(1.0, std::max(-1.0, c));
  *sb = static_cast<float>(std::sqrt(1.0 - c * c));
  *cb = static_cast<float>(c);
  *eta_out = static_cast<float>(eta);
  *zeta_out = static_cast<float>(zeta);
}

void attributesScalar(const double* p0, const double* n0, const float* P, const float* N, int n, float* sb,
                      float* cb, float* eta, float* zeta) {
  for (int k = 0; k < n; ++k)
    attributeScalar(p0, n0, P[3 * k], P[3 * k + 1], P[3 * k + 2], N[3 * k], N[3 * k + 1], N[3 * k + 2], sb + k, cb + k,
                    eta + k, zeta + k);
}

#ifdef KDES_SIMD_X86
// Four points per step in double lanes: the same IEEE operations per point (sqrt and
// division are correctly rounded in SIMD too; no FMA), so identical values.
KDES_TARGET_AVX2 void attributesAvx2(const double* p0, const double* n0, const float* P,
                                                    const float* N, int n, float* sb, float* cb, float* eta,
                                                    float* zeta) {
  const __m256d p0x = _mm256_set1_pd(p0[0]), p0y = _mm256_set1_pd(p0[1]), p0z = _mm256_set1_pd(p0[2]);
  const __m256d n0x = _mm256_set1_pd(n0[0]), n0y = _mm256_set1_pd(n0[1]), n0z = _mm256_set1_pd(n0[2]);
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), mone = _mm256_set1_pd(-1.0);
  const __m256i gx = _mm256_setr_epi32(0, 3, 6, 9, 0, 0, 0, 0);
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    const float* pk = P + 3 * k;
    const float* nk = N + 3 * k;
    const __m128i ix = _mm256_castsi256_si128(gx);
    const __m256d px = _mm256_cvtps_pd(_mm_i32gather_ps(pk, ix, 4));
    const __m256d py = _mm256_cvtps_pd(_mm_i32gather_ps(pk + 1, ix, 4));
    const __m256d pz = _mm256_cvtps_pd(_mm_i32gather_ps(pk + 2, ix, 4));
    const __m256d nx = _mm256_cvtps_pd(_mm_i32gather_ps(nk, ix, 4));
    const __m256d ny = _mm256_cvtps_pd(_mm_i32gather_ps(nk + 1, ix, 4));
    const __m256d nz = _mm256_cvtps_pd(_mm_i32gather_ps(nk + 2, ix, 4));
    const __m256d dx = _mm256_sub_pd(px, p0x), dy = _mm256_sub_pd(py, p0y), dz = _mm256_sub_pd(pz, p0z);
    const __m256d e =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(n0x, dx), _mm256_mul_pd(n0y, dy)), _mm256_mul_pd(n0z, dz));
    const __m256d sq =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
    // std::max(0.0, v) = (0 < v) ? v : 0
    const __m256d zv = _mm256_sub_pd(sq, _mm256_mul_pd(e, e));
    const __m256d z = _mm256_sqrt_pd(_mm256_blendv_pd(zero, zv, _mm256_cmp_pd(zero, zv, _CMP_LT_OQ)));
    const __m256d len = _mm256_sqrt_pd(
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(nx, nx), _mm256_mul_pd(ny, ny)), _mm256_mul_pd(nz, nz)));
    const __m256d dn =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(n0x, nx), _mm256_mul_pd(n0y, ny)), _mm256_mul_pd(n0z, nz));
    const __m256d pos = _mm256_cmp_pd(len, zero, _CMP_GT_OQ);
    __m256d c = _mm256_and_pd(_mm256_div_pd(dn, _mm256_blendv_pd(one, len, pos)), pos);
    // std::max(-1.0, c) = (-1 < c) ? c : -1; std::min(1.0, c) = (c < 1) ? c : 1
    c = _mm256_blendv_pd(mone, c, _mm256_cmp_pd(mone, c, _CMP_LT_OQ));
    c = _mm256_blendv_pd(one, c, _mm256_cmp_pd(c, one, _CMP_LT_OQ));
    const __m256d s = _mm256_sqrt_pd(_mm256_sub_pd(one, _mm256_mul_pd(c, c)));
    _mm_storeu_ps(sb + k, _mm256_cvtpd_ps(s));
    _mm_storeu_ps(cb + k, _mm256_cvtpd_ps(c));
    _mm_storeu_ps(eta + k, _mm256_cvtpd_ps(e));
    _mm_storeu_ps(zeta + k, _mm256_cvtpd_ps(z));
  }
  attributesScalar(p0, n0, P + 3 * k, N + 3 * k, n - k, sb + k, cb + k, eta + k, zeta + k);
}
#endif

}  // namespace

void spinAttributes(const double* p0, const double* n0, const float* points, const float* normals, int n,
                    SpinAttributes& out) {
  out.sin_beta.resize(static_cast<std::size_t>(n));
  out.cos_beta.resize(static_cast<std::size_t>(n));
  out.eta.resize(static_cast<std::size_t>(n));
  out.zeta.resize(static_cast<std::size_t>(n));
#ifdef KDES_SIMD_X86
  if (simd::haveAvx2()) {
    attributesAvx2(p0, n0, points, normals, n, out.sin_beta.data(), out.cos_beta.data(), out.eta.data(),
                   out.zeta.data());
    return;
  }
#endif
  attributesScalar(p0, n0, points, normals, n, out.sin_beta.data(), out.cos_beta.data(), out.eta.data(),
                   out.zeta.data());
}

Eigen::MatrixXd spinAngleBasis(const SpinKernelParams& p) {
  const Eigen::VectorXd t = linspace(0.0, 2.0 * M_PI, p.n_angles);
  Eigen::MatrixXd B(2, p.n_angles);
  for (int i = 0; i < p.n_angles; ++i) {
    B(0, i) = std::sin(t[i]);
    B(1, i) = std::cos(t[i]);
  }
  return B;
}

Eigen::MatrixXd spinCoordinateBasis(const SpinKernelParams& p) {
  return gridBasis({linspace(p.eta_lo, p.eta_hi, p.n_eta), linspace(p.zeta_lo, p.zeta_hi, p.n_zeta)});
}

Eigen::MatrixXd spinJointGram(const SpinKernelParams& p) {
  const Eigen::MatrixXd A = spinAngleBasis(p), S = spinCoordinateBasis(p);
  return jointGram(gaussianKernel(A, A, p.gamma_angle), gaussianKernel(S, S, p.gamma_spin));
}

SpinKernelMap::SpinKernelMap(const SpinKernelParams& params, const KernelPCAProjection& projection)
    : params_(params), dim_(projection.dim()) {
  const Eigen::MatrixXd& E = projection.E;
  if (E.cols() != params.mapSize())
    throw std::invalid_argument("SpinKernelMap: projection has " + std::to_string(E.cols()) +
                                " columns, the kernel map has " + std::to_string(params.mapSize()));
  if (params.n_eta > 64 || params.n_zeta > 64) throw std::invalid_argument("SpinKernelMap: at most 64 spin grid values per axis");
  const Eigen::MatrixXd A = spinAngleBasis(params);
  for (int i = 0; i < params.n_angles; ++i) {
    sin_t_.push_back(static_cast<float>(A(0, i)));
    cos_t_.push_back(static_cast<float>(A(1, i)));
  }
  const Eigen::VectorXd xs = linspace(params.eta_lo, params.eta_hi, params.n_eta);
  const Eigen::VectorXd ys = linspace(params.zeta_lo, params.zeta_hi, params.n_zeta);
  for (int i = 0; i < params.n_eta; ++i) x_.push_back(static_cast<float>(xs[i]));
  for (int i = 0; i < params.n_zeta; ++i) y_.push_back(static_cast<float>(ys[i]));
  const int M = params.mapSize();
  projection_t_.resize(static_cast<std::size_t>(M) * dim_);
  for (int m = 0; m < M; ++m)
    for (int k = 0; k < dim_; ++k) projection_t_[static_cast<std::size_t>(m) * dim_ + k] = static_cast<float>(E(k, m));

  // ---- factored path: factor eigenbases, support and coefficients.
  const int na = params.n_angles, ne = params.n_eta, nz = params.n_zeta;
  std::vector<Eigen::MatrixXd> U(3);
  std::vector<Eigen::Index> support;
  Eigen::MatrixXd C;
  const auto* ks = projection.kronecker.get();
  if (ks && ks->factor_eigenvectors.size() == 3 && ks->factor_eigenvectors[0].rows() == na &&
      ks->factor_eigenvectors[1].rows() == ne && ks->factor_eigenvectors[2].rows() == nz) {
    for (int d = 0; d < 3; ++d) U[d] = ks->factor_eigenvectors[static_cast<std::size_t>(d)];
    support = ks->support;
    C = ks->coefficients;
  } else {
    const Eigen::MatrixXd X = xs.transpose(), Y = ys.transpose();
    const Eigen::MatrixXd F[3] = {gaussianKernel(A, A, params.gamma_angle), gaussianKernel(X, X, params.gamma_spin),
                                  gaussianKernel(Y, Y, params.gamma_spin)};
    for (int d = 0; d < 3; ++d) {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (F[d] + F[d].transpose()));
      U[d] = es.eigenvectors();
    }
    // C_full(k, i + na (j + ne l)) = sum E(k, t + na (x + ne y)) Ua(t, i) Ue(x, j) Uz(y, l).
    Eigen::MatrixXd Cf(dim_, M);
    for (int k = 0; k < dim_; ++k) {
      const Eigen::MatrixXd T = Eigen::Map<const Eigen::MatrixXd>(E.row(k).eval().data(), na, ne * nz);
      const Eigen::MatrixXd T1 = U[0].transpose() * T;  // na x (ne nz)
      for (int i = 0; i < na; ++i) {
        const Eigen::MatrixXd Q = Eigen::Map<const Eigen::MatrixXd>(T1.row(i).eval().data(), ne, nz);
        const Eigen::MatrixXd R = U[1].transpose() * Q * U[2];  // ne x nz
        for (int l = 0; l < nz; ++l)
          for (int j = 0; j < ne; ++j) Cf(k, i + na * (j + ne * l)) = R(j, l);
      }
    }
    const double cut = 1e-10 * Cf.cwiseAbs().maxCoeff();
    for (int sidx = 0; sidx < M; ++sidx)
      if (Cf.col(sidx).cwiseAbs().maxCoeff() > cut) support.push_back(sidx);
    C.resize(dim_, static_cast<Eigen::Index>(support.size()));
    for (std::size_t c = 0; c < support.size(); ++c) C.col(static_cast<Eigen::Index>(c)) = Cf.col(support[c]);
  }
  // The dense path is cheaper when the support is most of the map.
  if (static_cast<int>(support.size()) > M / 2) return;
  factored_ = true;

  std::vector<int> alpha_cols, pair_cols;  // factor columns used
  std::vector<std::pair<int, int>> pairs;
  for (Eigen::Index flat : support) {
    const int i = static_cast<int>(flat % na), j = static_cast<int>((flat / na) % ne), l = static_cast<int>(flat / (na * ne));
    auto ai = std::find(alpha_cols.begin(), alpha_cols.end(), i);
    if (ai == alpha_cols.end()) alpha_cols.push_back(i), ai = alpha_cols.end() - 1;
    auto pi = std::find(pairs.begin(), pairs.end(), std::make_pair(j, l));
    if (pi == pairs.end()) pairs.push_back({j, l}), pi = pairs.end() - 1;
    support_alpha_.push_back(static_cast<int>(ai - alpha_cols.begin()));
    support_pair_.push_back(static_cast<int>(pi - pairs.begin()));
  }
  n_alpha_ = static_cast<int>(alpha_cols.size());
  n_pairs_ = static_cast<int>(pairs.size());
  // alpha table over beta in [0, pi], nodes m = -1 .. intervals + 1 (stored at m + 1).
  const int nodes = table_intervals_ + 3;
  alpha_table_.resize(static_cast<std::size_t>(nodes) * n_alpha_);
  const double h = M_PI / table_intervals_;
  for (int m = 0; m < nodes; ++m) {
    const double beta = (m - 1) * h;
    const double sb = std::sin(beta), cb = std::cos(beta);
    Eigen::VectorXd a(na);
    for (int t = 0; t < na; ++t)
      a[t] = std::exp(-params.gamma_angle * ((sb - A(0, t)) * (sb - A(0, t)) + (cb - A(1, t)) * (cb - A(1, t))));
    for (int c = 0; c < n_alpha_; ++c)
      alpha_table_[static_cast<std::size_t>(m) * n_alpha_ + c] = static_cast<float>(U[0].col(alpha_cols[c]).dot(a));
  }
  ueta_.resize(static_cast<std::size_t>(ne) * ne);
  uzeta_.resize(static_cast<std::size_t>(nz) * nz);
  for (int x = 0; x < ne; ++x)
    for (int j = 0; j < ne; ++j) ueta_[static_cast<std::size_t>(x) * ne + j] = static_cast<float>(U[1](x, j));
  for (int y = 0; y < nz; ++y)
    for (int l = 0; l < nz; ++l) uzeta_[static_cast<std::size_t>(y) * nz + l] = static_cast<float>(U[2](y, l));
  for (const auto& pr : pairs) {
    pair_eta_.push_back(pr.first);
    pair_zeta_.push_back(pr.second);
  }
  coef_t_.resize(support.size() * dim_);
  for (std::size_t c = 0; c < support.size(); ++c)
    for (int k = 0; k < dim_; ++k) coef_t_[c * dim_ + k] = static_cast<float>(C(k, static_cast<Eigen::Index>(c)));
}

namespace {

inline int alphaStride(int n_alpha) { return (n_alpha + 7) & ~7; }

// alpha[c * n + p] = scratch[p * alphaStride(n_alpha) + c] for c < n_alpha, p < n.
void transposeAlphaScalar(const float* scratch, int p_begin, int n, int n_alpha, float* alpha) {
  const std::size_t S = static_cast<std::size_t>(alphaStride(n_alpha)), N = static_cast<std::size_t>(n);
  for (int c = 0; c < n_alpha; ++c) {
    float* dst = alpha + static_cast<std::size_t>(c) * N;
    for (int p = p_begin; p < n; ++p) dst[p] = scratch[static_cast<std::size_t>(p) * S + static_cast<std::size_t>(c)];
  }
}

#ifdef KDES_SIMD_X86
// 8 x 8 blocks transposed in registers (pure data movement).
KDES_TARGET_AVX2 void transposeAlphaAvx2(const float* scratch, int n, int n_alpha, float* alpha) {
  const std::size_t S = static_cast<std::size_t>(alphaStride(n_alpha)), N = static_cast<std::size_t>(n);
  int p0 = 0;
  for (; p0 + 8 <= n; p0 += 8) {
    for (int c0 = 0; c0 < n_alpha; c0 += 8) {
      const float* src = scratch + static_cast<std::size_t>(p0) * S + static_cast<std::size_t>(c0);
      __m256 r0 = _mm256_loadu_ps(src), r1 = _mm256_loadu_ps(src + S), r2 = _mm256_loadu_ps(src + 2 * S),
             r3 = _mm256_loadu_ps(src + 3 * S), r4 = _mm256_loadu_ps(src + 4 * S), r5 = _mm256_loadu_ps(src + 5 * S),
             r6 = _mm256_loadu_ps(src + 6 * S), r7 = _mm256_loadu_ps(src + 7 * S);
      const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1), t2 = _mm256_unpacklo_ps(r2, r3),
                   t3 = _mm256_unpackhi_ps(r2, r3), t4 = _mm256_unpacklo_ps(r4, r5), t5 = _mm256_unpackhi_ps(r4, r5),
                   t6 = _mm256_unpacklo_ps(r6, r7), t7 = _mm256_unpackhi_ps(r6, r7);
      const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE),
                   u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE),
                   u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xEE),
                   u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
      __m256 out[8];
      out[0] = _mm256_permute2f128_ps(u0, u4, 0x20);
      out[1] = _mm256_permute2f128_ps(u1, u5, 0x20);
      out[2] = _mm256_permute2f128_ps(u2, u6, 0x20);
      out[3] = _mm256_permute2f128_ps(u3, u7, 0x20);
      out[4] = _mm256_permute2f128_ps(u0, u4, 0x31);
      out[5] = _mm256_permute2f128_ps(u1, u5, 0x31);
      out[6] = _mm256_permute2f128_ps(u2, u6, 0x31);
      out[7] = _mm256_permute2f128_ps(u3, u7, 0x31);
      const int cn = std::min(8, n_alpha - c0);
      for (int l = 0; l < cn; ++l)
        _mm256_storeu_ps(alpha + static_cast<std::size_t>(c0 + l) * N + static_cast<std::size_t>(p0), out[l]);
    }
  }
  transposeAlphaScalar(scratch, p0, n, n_alpha, alpha);
}
#endif

void transposeAlpha(const float* scratch, int n, int n_alpha, float* alpha) {
#ifdef KDES_SIMD_X86
  if (simd::haveAvx2()) {
    transposeAlphaAvx2(scratch, n, n_alpha, alpha);
    return;
  }
#endif
  transposeAlphaScalar(scratch, 0, n, n_alpha, alpha);
}

// alpha[c][p] = cubic interpolation of the table at beta_p; sigma[q][p] = (U_e^T s_eta)(U_z^T s_zeta)
// for each used pair q. Row-major over points so the later dot products run along p. The
// eta / zeta kernels, their factor-basis products and the pair products run along p too
// (rows of n floats in `scratch`, max(2 nx + 2 ny, n_alpha rounded up to 8) n of them; the scratch first
// holds alpha point-major), so they vectorise across points;
// each value is computed with the same operations in the same order as point by point.
KDES_CLONES_AVX2 void factorRows(
    const float* sb, const float* cb, const float* eta, const float* zeta, int n, const float* table, int n_alpha,
    int intervals, const float* xs, int nx, const float* ys, int ny, float gs, const float* ueta, const float* uzeta,
    const int* pair_eta, const int* pair_zeta, int n_pairs, float* alpha, float* sigma, float* scratch) {
  const float inv_h = static_cast<float>(intervals / M_PI);
  for (int p = 0; p < n; ++p) {
    const float beta = std::atan2(sb[p], cb[p]);  // in [0, pi]: sin beta >= 0
    float q = beta * inv_h;
    q = q < 0.f ? 0.f : (q > static_cast<float>(intervals) ? static_cast<float>(intervals) : q);
    int m = static_cast<int>(q);
    if (m >= intervals) m = intervals - 1;
    const float t = q - static_cast<float>(m);
    const float tm1 = t - 1.f, tm2 = t - 2.f, tp1 = t + 1.f;
    const float w0 = -t * tm1 * tm2 * (1.f / 6.f), w1 = tp1 * tm1 * tm2 * 0.5f, w2 = -tp1 * t * tm2 * 0.5f,
                w3 = tp1 * t * tm1 * (1.f / 6.f);
    const float* r0 = table + static_cast<std::size_t>(m) * n_alpha;  // node m - 1
    const float* r1 = r0 + n_alpha;
    const float* r2 = r1 + n_alpha;
    const float* r3 = r2 + n_alpha;
    // Point-major into the scratch (contiguous, vectorises over c; row stride n_alpha
    // rounded up to 8), transposed below.
    float* ap = scratch + static_cast<std::size_t>(p) * alphaStride(n_alpha);
    for (int c = 0; c < n_alpha; ++c) ap[c] = w0 * r0[c] + w1 * r1[c] + w2 * r2[c] + w3 * r3[c];
  }
  const std::size_t N = static_cast<std::size_t>(n);
  transposeAlpha(scratch, n, n_alpha, alpha);
  float* ex = scratch;       // nx rows: s_eta
  float* ez = ex + nx * N;   // ny rows: s_zeta
  float* pe = ez + ny * N;   // nx rows: U_e^T s_eta
  float* pz = pe + nx * N;   // ny rows: U_z^T s_zeta
  for (int i = 0; i < nx; ++i) gaussRow(eta, xs[i], gs, n, ex + i * N);
  for (int j = 0; j < ny; ++j) gaussRow(zeta, ys[j], gs, n, ez + j * N);
  // sigma_j = U_e(:, j)^T s_eta, tau_l = U_z(:, l)^T s_zeta for every factor column (sums
  // over i in increasing order from 0), then the used pairs' products.
  for (int j = 0; j < nx; ++j) {
    float* out = pe + j * N;
    for (int p = 0; p < n; ++p) out[p] = 0.f;
    for (int i = 0; i < nx; ++i) {
      const float u = ueta[static_cast<std::size_t>(i) * nx + j];
      const float* in = ex + i * N;
      for (int p = 0; p < n; ++p) out[p] += in[p] * u;
    }
  }
  for (int l = 0; l < ny; ++l) {
    float* out = pz + l * N;
    for (int p = 0; p < n; ++p) out[p] = 0.f;
    for (int i = 0; i < ny; ++i) {
      const float u = uzeta[static_cast<std::size_t>(i) * ny + l];
      const float* in = ez + i * N;
      for (int p = 0; p < n; ++p) out[p] += in[p] * u;
    }
  }
  for (int c = 0; c < n_pairs; ++c) {
    const float* a = pe + static_cast<std::size_t>(pair_eta[c]) * N;
    const float* b = pz + static_cast<std::size_t>(pair_zeta[c]) * N;
    float* out = sigma + static_cast<std::size_t>(c) * N;
    for (int p = 0; p < n; ++p) out[p] = a[p] * b[p];
  }
}

// coords[s] = sum_p alpha[sa[s]][p] sigma[sp[s]][p], 16 partial sums (vectorisable
// without reassociation), combined in double.
KDES_CLONES_AVX2 void supportDots(const float* alpha, const float* sigma, int n,
                                                                   const int* sa, const int* sp, int ns, float* coords) {
  for (int s = 0; s < ns; ++s) {
    const float* a = alpha + static_cast<std::size_t>(sa[s]) * n;
    const float* b = sigma + static_cast<std::size_t>(sp[s]) * n;
    float acc[16] = {0.f};
    int p = 0;
    for (; p + 16 <= n; p += 16)
      for (int l = 0; l < 16; ++l) acc[l] += a[p + l] * b[p + l];
    double total = 0;
    for (; p < n; ++p) total += static_cast<double>(a[p]) * b[p];
    for (int l = 0; l < 16; ++l) total += acc[l];
    coords[s] = static_cast<float>(total);
  }
}

}  // namespace

void SpinKernelMap::describe(const SpinAttributes& attrs, float* out, Workspace& ws) const {
  if (!factored_) {
    describeDense(attrs, out, ws);
    return;
  }
  const int n = attrs.size();
  const int ns = static_cast<int>(support_alpha_.size());
  ws.alpha.resize(static_cast<std::size_t>(n_alpha_) * n);
  ws.sigma.resize(static_cast<std::size_t>(n_pairs_) * n);
  ws.coords.resize(ns);
  ws.a.resize(static_cast<std::size_t>(std::max(2 * (params_.n_eta + params_.n_zeta), alphaStride(n_alpha_))) *
              n);  // factorRows' scratch
  factorRows(attrs.sin_beta.data(), attrs.cos_beta.data(), attrs.eta.data(), attrs.zeta.data(), n, alpha_table_.data(),
             n_alpha_, table_intervals_, x_.data(), params_.n_eta, y_.data(), params_.n_zeta,
             static_cast<float>(params_.gamma_spin), ueta_.data(), uzeta_.data(), pair_eta_.data(), pair_zeta_.data(),
             n_pairs_, ws.alpha.data(), ws.sigma.data(), ws.a.data());
  supportDots(ws.alpha.data(), ws.sigma.data(), n, support_alpha_.data(), support_pair_.data(), ns, ws.coords.data());
  const float inv_n = 1.f / static_cast<float>(n);
  for (float& v : ws.coords) v *= inv_n;
  project(coef_t_.data(), ws.coords.data(), ns, dim_, out);
}

void SpinKernelMap::describeDense(const SpinAttributes& attrs, float* out, Workspace& ws) const {
  const int n = attrs.size();
  const int na = params_.n_angles, ns = params_.n_eta * params_.n_zeta, M = params_.mapSize();
  ws.a.resize(static_cast<std::size_t>(n) * na);
  ws.s.resize(static_cast<std::size_t>(n) * ns);
  ws.map.assign(M, 0.f);
  kernelRows(attrs.sin_beta.data(), attrs.cos_beta.data(), attrs.eta.data(), attrs.zeta.data(), n, sin_t_.data(),
             cos_t_.data(), na, static_cast<float>(params_.gamma_angle), x_.data(), params_.n_eta, y_.data(),
             params_.n_zeta, static_cast<float>(params_.gamma_spin), ws.a.data(), ws.s.data());
  outerSum(ws.a.data(), ws.s.data(), n, na, ns, ws.map.data());
  const float inv_n = 1.f / static_cast<float>(n);
  for (float& v : ws.map) v *= inv_n;
  project(projection_t_.data(), ws.map.data(), M, dim_, out);
}

Eigen::VectorXd SpinKernelMap::exactMap(const SpinAttributes& attrs) const {
  const int na = params_.n_angles, nx = params_.n_eta, ny = params_.n_zeta;
  Eigen::VectorXd map = Eigen::VectorXd::Zero(params_.mapSize());
  for (int p = 0; p < attrs.size(); ++p)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double de = attrs.eta[p] - static_cast<double>(x_[i]), dz = attrs.zeta[p] - static_cast<double>(y_[j]);
        const double sv = std::exp(-params_.gamma_spin * (de * de + dz * dz));
        for (int t = 0; t < na; ++t) {
          const double ds = attrs.sin_beta[p] - static_cast<double>(sin_t_[t]);
          const double dc = attrs.cos_beta[p] - static_cast<double>(cos_t_[t]);
          map[t + na * (i + nx * j)] += sv * std::exp(-params_.gamma_angle * (ds * ds + dc * dc));
        }
      }
  return map / std::max(1, attrs.size());
}

}  // namespace kdes::core
