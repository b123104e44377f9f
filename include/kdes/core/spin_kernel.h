#pragma once
// The kernel map of the Spin (normal) kernel descriptor, PCL-free.
//
// For a reference point p0 with normal n0 and a neighbour p with normal n (Bo, Ren, Fox,
// IROS 2011; package kdes_2.0 normalkdes_dense):
//   eta  = n0 . (p - p0)                       signed height above the tangent plane
//   zeta = sqrt(||p - p0||^2 - eta^2)           distance from the normal line
//   beta = angle between n0 and n, used as (sin beta, cos beta)
// The attribute kernels are Gaussian against fixed bases:
//   angle  a_t(beta) = exp(-gamma_a ||(sin beta, cos beta) - (sin t, cos t)||^2),
//          t = linspace(0, 2 pi, n_angles) (package: 50 points, both ends included, gamma_a 3)
//   spin   s_xy(eta, zeta) = exp(-gamma_s ((eta - x)^2 + (zeta - y)^2)),
//          x = linspace(-0.05, 0.05, 10), y = linspace(0, 0.05, 5) m (gamma_s 300)
// The kernel map is the mean over the region's points of the joint vector a (x) s
// (angle index fastest, then x, then y: the package's order, 50 x 50 = 2500 values) and
// the descriptor is E times the map (E = 200 x 2500 kernel-PCA projection).
//
// Fast path (exact up to ~1e-7). The joint Gram is kron(K_zeta, K_eta, K_angle) and each
// kernel vector factorises the same way, so in the factors' eigenbases (U_a, U_e, U_z)
// the map's coordinate on the Kronecker eigenvector w = U_z(:,k) (x) U_e(:,j) (x) U_a(:,i)
// is the mean over points of  alpha_i(beta) * sigma_j(eta) * tau_k(zeta),  with
// alpha = U_a^T a(beta), sigma = U_e^T s_eta(eta), tau = U_z^T s_zeta(zeta). Writing
// E = C W^T (W: the few Kronecker eigenvectors E uses, the "support"; C: dim x |support|,
// given by learnKernelPCAKronecker, or computed as E W and pruned below 1e-10 max|C| for
// any other E such as the reference's), a descriptor is C times |support| means of
// products, never forming the 2500-dimensional map. alpha(beta) is tabulated on
// [0, pi] (1024 intervals, cubic Lagrange interpolation). Falls back to the dense product
// when the support is large.
#include <Eigen/Core>
#include <vector>

#include "kdes/core/kpca.h"

namespace kdes::core {

struct SpinKernelParams {
  int n_angles = 50;         ///< package: theta = linspace(0, 2 pi, 50)
  double gamma_angle = 3.0;  ///< package kparam(1:2)
  int n_eta = 10;            ///< package: sx = linspace(-0.05, 0.05, 10)
  double eta_lo = -0.05, eta_hi = 0.05;
  int n_zeta = 5;  ///< package: sy = linspace(0, 0.05, 5)
  double zeta_lo = 0.0, zeta_hi = 0.05;
  double gamma_spin = 300.0;  ///< package kparam(3:4), 1 / m^2

  int mapSize() const { return n_angles * n_eta * n_zeta; }
};

/// \brief 2 x n_angles: columns (sin t, cos t).
Eigen::MatrixXd spinAngleBasis(const SpinKernelParams& p);
/// \brief 2 x (n_eta n_zeta): columns (x, y), x fastest.
Eigen::MatrixXd spinCoordinateBasis(const SpinKernelParams& p);
/// \brief Gram matrix of the joint basis (angle fastest), the input of learnKernelPCA.
Eigen::MatrixXd spinJointGram(const SpinKernelParams& p);

/// \brief The attributes of one neighbour p (normal n) of the reference p0 (normal n0), computed in
/// double: eta = n0 . (p - p0), zeta = sqrt(max(0, |p - p0|^2 - eta^2)), cos beta =
/// n0 . n / |n| clamped to [-1, 1] (0 when n = 0: a missing normal, as the package stores
/// it), sin beta = sqrt(1 - cos^2).
struct SpinAttribute {
  float sin_beta, cos_beta, eta, zeta;
};
SpinAttribute spinAttribute(const Eigen::Vector3d& p0, const Eigen::Vector3d& n0, const Eigen::Vector3d& p,
                            const Eigen::Vector3d& n);

/// \brief Per-point attributes of a region, structure of arrays.
struct SpinAttributes {
  std::vector<float> sin_beta, cos_beta, eta, zeta;
  void clear() { sin_beta.clear(); cos_beta.clear(); eta.clear(); zeta.clear(); }
  void push(const SpinAttribute& a) { push(a.sin_beta, a.cos_beta, a.eta, a.zeta); }
  void push(float sb, float cb, float e, float z) {
    sin_beta.push_back(sb);
    cos_beta.push_back(cb);
    eta.push_back(e);
    zeta.push_back(z);
  }
  int size() const { return static_cast<int>(eta.size()); }
};

/// \brief The attributes of n neighbours at once, identical to spinAttribute point by point:
/// points and normals packed x, y, z floats (a missing normal given as 0, 0, 0), p0 and
/// n0 in double. Replaces `out`'s contents. Vectorised (AVX2 double lanes, chosen at run
/// time; the same IEEE operations per point in the same order).
void spinAttributes(const double* p0, const double* n0, const float* points, const float* normals, int n,
                    SpinAttributes& out);

class SpinKernelMap {
 public:
  /// \brief projection.E: dim x mapSize() (kernel-PCA rows); its Kronecker structure, when set,
  /// must come from the factors {K_angle, K_eta, K_zeta} of these params.
  SpinKernelMap(const SpinKernelParams& params, const KernelPCAProjection& projection);

  int dim() const { return dim_; }
  const SpinKernelParams& params() const { return params_; }

  struct Workspace {
    std::vector<float> a, s, map;
    std::vector<float> alpha, sigma, coords;
  };

  /// \brief out[0..dim) = E * (mean over points of a (x) s). n = attrs.size() > 0.
  void describe(const SpinAttributes& attrs, float* out, Workspace& ws) const;
  /// \brief The same through the dense 2500-dimensional map (reference for tests).
  void describeDense(const SpinAttributes& attrs, float* out, Workspace& ws) const;

  bool factored() const { return factored_; }
  int supportSize() const { return static_cast<int>(support_alpha_.size()); }

  /// \brief The exact mean kernel map (mapSize values, double), for tests.
  Eigen::VectorXd exactMap(const SpinAttributes& attrs) const;

 private:
  SpinKernelParams params_;
  int dim_ = 0;
  std::vector<float> sin_t_, cos_t_, x_, y_;
  std::vector<float> projection_t_;  ///< mapSize x dim (transposed E), row per map entry

  // Factored path.
  bool factored_ = false;
  int n_alpha_ = 0, n_pairs_ = 0;      ///< used angle eigen-columns; used (eta, zeta) pairs
  int table_intervals_ = 1024;
  std::vector<float> alpha_table_;     ///< (intervals + 3) x n_alpha_, node m = -1 .. intervals + 1
  std::vector<float> ueta_, uzeta_;    ///< U_eta (n_eta x n_eta), U_zeta (n_zeta x n_zeta), row-major
  std::vector<int> pair_eta_, pair_zeta_;  ///< factor columns of each used pair
  std::vector<int> support_alpha_, support_pair_;  ///< per support element
  std::vector<float> coef_t_;          ///< |support| x dim (transposed C)
};

}  // namespace kdes::core
