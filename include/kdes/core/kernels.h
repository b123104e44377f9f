#pragma once
// Gaussian attribute kernels, k(a, b) = exp(-gamma ||a - b||^2), between the columns of
// two attribute matrices. Match kernels of the kernel descriptors are sums of products
// of such kernels (Bo, Ren, Fox, "Kernel descriptors for visual recognition", NIPS 2010).
#include <Eigen/Core>

namespace kdes::core {

/// \brief K(i, j) = exp(-gamma ||A.col(i) - B.col(j)||^2). A is d x n, B is d x m; K is n x m.
/// \param A, B   points as columns (d x n and d x m)
/// \param gamma  kernel width (> 0)
Eigen::MatrixXd gaussianKernel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double gamma);

/// \brief Squared Euclidean distances between the columns of A (d x n) and B (d x m).
Eigen::MatrixXd squaredDistances(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

}  // namespace kdes::core
