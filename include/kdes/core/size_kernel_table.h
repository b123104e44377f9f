#pragma once
// Tabulated, projected size kernel: the hot loop of the Size kernel descriptor.
//
// A size descriptor is F = E r with r_j = (1/n) sum_p exp(-gamma (d_p - u_j)^2): the mean
// kernel vector of the n distances d_p against the basis distances u_j (Bo, Ren, Fox,
// IROS 2011; package: gamma 30, 100 basis distances in [0, 1] m, E = 50 x 100).
// Both steps are linear in the distance distribution, so
//   F = (1/n) sum_p g(d_p),   g(d) = E k(d, u)   (a smooth curve in R^dim).
// g is tabulated at nodes d_m = m h (m = -1 .. M) and each distance spreads its weight on
// its four nearest nodes with cubic Lagrange weights ("cubic binning", the transpose of
// cubic interpolation). The result equals the exact F with g replaced by its piecewise
// cubic interpolant, so the error per component is at most
//   (9/16)/24 h^4 max|g''''| <= 0.0234 h^4 12 gamma^2 sum_j |E_kj|,
// about 1e-7 for the package's E at h = 2.5 mm (measured in test_size_kdes). The cost
// per keypoint is n (binning) + dim x (nodes touched) instead of n x (basis + dim).
// Distances beyond the table end contribute nothing (every kernel value is below 1e-12
// there; they still count in n).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace kdes::core {

class SizeKernelTable {
 public:
  /// \brief basis: the u_j (N); gamma: kernel width; projection: dim x N (rows applied to r).
  /// step h in metres; the table reaches max(u) + sqrt(-ln(1e-12) / gamma).
  SizeKernelTable(const Eigen::VectorXd& basis, double gamma, const Eigen::MatrixXd& projection,
                  double step = 0.0025);

  int dim() const { return dim_; }
  double step() const { return step_; }
  double tableEnd() const { return d_end_; }

  /// \brief Scratch for accumulate(); one per thread.
  struct Workspace {
    std::vector<double> weights;
    std::vector<double> acc;
  };

  /// \brief out[0..dim) = (1/n) sum_p g(d[p]) (cubic-binned); n must be > 0. Negative or NaN
  /// distances are a programming error (not checked in release builds).
  void accumulate(const float* d, int n, float* out, Workspace& ws) const;

  /// \brief The exact (1/n) sum_p E k(d_p, u), for tests and far distances.
  void exact(const float* d, int n, float* out) const;

 private:
  int dim_ = 0;
  int nodes_ = 0;  ///< nodes m = -1 .. nodes_ - 2, stored at m + 1
  double step_ = 0;
  double d_end_ = 0;  ///< distances >= d_end_ use exact()
  double gamma_ = 0;
  Eigen::VectorXd basis_;
  Eigen::MatrixXd projection_;
  std::vector<float> table_;  ///< nodes_ x dim_, node-major
};

}  // namespace kdes::core
