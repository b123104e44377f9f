#pragma once
// Kernel maps of dense patches with a separable spatial kernel.
//
// The kernel map of a patch P against a joint basis {(b_t, s_k)} is
//   r_P(t, k) = sum_{z in P} w_z  k_a(x_z, b_t)  k_s(pos_z, s_k),
// the attribute index t fastest (the reference package's order). With the spatial
// basis a grid s_k = (v_a, h_b), k = a + n_a * b (v compared with the pixel's ROW offset,
// h with its COLUMN offset, both divided by the patch size: the package's [yy xx] order),
// and a Gaussian spatial kernel, k_s factorises:
//   k_s(pos_z, s_k) = Ky(i_z, a) * Kx(c_z, b),  Ky(i, a) = exp(-gamma_s (i / patch - v_a)^2)
// for the pixel's row offset i_z and column offset c_z in the patch. Then
//   r_P(t, a, b) = sum_i Ky(i, a) sum_c Kx(c, b) A(t, y0 + i, x0 + c),
// where A(t, y, x) = w(y, x) k_a(x_(y,x), b_t) does not depend on the patch (a per-patch
// weight normalisation is a scale applied afterwards). The inner sum is shared by all
// patches of one grid column; the whole map costs (n_t n_b patch) per row and column
// offset instead of (n_t n_a n_b patch^2) per patch.
//
// The same routine computes a map in any factor basis: pass attributes and Ky, Kx already
// multiplied by the factors' eigenvectors (see KroneckerStructure in kpca.h) and only the
// needed columns.
#include <Eigen/Core>
#include <vector>

#include "kdes/core/dense_grid.h"

namespace kdes::core {

/// \brief Ky(i, a) = exp(-gamma (i / patch_size - basis[a])^2), i = 0..patch_size-1: the 1-D
/// spatial kernel of the package (pixel offsets normalised to [0, 1)).
/// \param patch_size  pixels along the patch side (rows of the result)
/// \param basis       the 1-D spatial basis points in [0, 1] (columns of the result)
/// \param gamma       kernel width gamma_s
Eigen::MatrixXd spatialKernel1D(int patch_size, const Eigen::VectorXd& basis, double gamma);

/// \brief Kernel maps of every patch, one column per patch (in `patches` order):
/// maps(t + n_t * (a + n_a * b), p) = sum_{i,c} A(t, y0 + i, x0 + c) Ky(i, a) Kx(c, b).
/// `attributes` is n_t x (width * height) with pixel (x, y) in column y + height * x
/// (column-major image, as MATLAB stores it). Ky, Kx are patch_size x n_a and
/// patch_size x n_b. Patches with the same top-left x must be consecutive for speed (any
/// order is correct). Throws std::invalid_argument on inconsistent sizes or a patch that
/// leaves the image.
/// \param attributes     A, n_t x (width * height), weights already applied
/// \param width, height  image size
/// \param patches        top-left corners (from denseGrid)
/// \param patch_size     patch side
/// \param Ky, Kx         vertical and horizontal 1-D spatial kernels (spatialKernel1D)
/// \param maps           out: (n_t n_a n_b) x patches
template <typename Scalar>
void patchKernelMaps(const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& attributes, int width,
                     int height, const std::vector<GridPatch>& patches, int patch_size,
                     const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Ky,
                     const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& Kx,
                     Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& maps);

}  // namespace kdes::core
