#pragma once
// Finite bases that make match kernels finite-dimensional: grids over an attribute space
// and joint (product) bases of an attribute basis and a spatial basis.
//
// A joint basis of attribute basis A (d_a x n_a, kernel gamma_a) and spatial basis S
// (d_s x n_s, kernel gamma_s) has n_a * n_s elements, attribute index FASTEST
// (element j + n_a * k pairs A.col(j) with S.col(k), the reference package's order).
// Its Gram matrix is the Kronecker product K_S (x) K_A.
#include <Eigen/Core>
#include <vector>

namespace kdes::core {

/// \brief n evenly spaced values from lo to hi inclusive (n = 1 gives lo).
Eigen::VectorXd linspace(double lo, double hi, int n);

/// \brief Cartesian grid over the given axes, one column per grid point, first axis fastest.
/// gridBasis({xs, ys}) is 2 x (|xs| |ys|) with column i + |xs| j = (xs[i], ys[j]).
Eigen::MatrixXd gridBasis(const std::vector<Eigen::VectorXd>& axes);

/// \brief Gram matrix of the joint basis: kron(K_spatial, K_attribute), attribute index fastest.
Eigen::MatrixXd jointGram(const Eigen::MatrixXd& attribute_gram, const Eigen::MatrixXd& spatial_gram);

}  // namespace kdes::core
