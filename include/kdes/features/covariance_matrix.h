#pragma once
// Covariance descriptor maths: covariance of per-point features, regularisation, matrix
// logarithm and the log-Euclidean vectorisation (Fehr, Beksi, Zermas, Papanikolopoulos,
// "RGB-D Object Classification Using Covariance Descriptors", ICRA 2014; the metric is
// Arsigny et al.'s log-Euclidean one). Plain Eigen, no PCL: the pcl::Feature adapter
// (covariance_estimation.h) and the frame front end (covariance_descriptor.h) call these.
//
// Given N points with d features each (rows F_i of an N x d matrix F):
//   mu = (1/N) sum_i F_i,        C = (1/(N-1)) sum_i (F_i - mu)(F_i - mu)^T,
// accumulated in double in two passes (mean first, then centred products), then
// symmetrised, C <- (C + C^T)/2.
// Regularisation (a ridge tied to the matrix scale, not eigenvalue clamping):
//   C_reg = C + eps I,   eps = max(relative_eps * trace(C) / d, absolute_eps),
// so a constant feature (a zero eigenvalue) gets the finite eigenvalue eps and C_reg is
// symmetric positive definite. relative_eps = 1e-6 by default; absolute_eps = 1e-12 only
// matters when every feature is constant.
// Matrix log through the symmetric eigen-decomposition C_reg = V diag(lambda) V^T:
//   log C_reg = V diag(log lambda) V^T.
// Vectorisation: the upper triangle of L = log C_reg, row by row,
//   v = (L_00, sqrt2 L_01, ..., sqrt2 L_0,d-1, L_11, sqrt2 L_12, ..., L_d-1,d-1),
// d(d+1)/2 values; off-diagonals carry sqrt(2) because each appears twice in the
// Frobenius norm, so ||v(A) - v(B)||_2 = ||log A - log B||_F (the log-Euclidean distance).
#include <Eigen/Core>
#include <string>

namespace kdes {

/** \brief How the covariance is made positive definite before the log. */
struct CovarianceMatrixOptions {
  double relative_eps =
      1e-6;  ///< ridge = relative_eps * trace(C)/d (our choice; the paper gives none)
  double absolute_eps = 1e-12;  ///< lower bound of the ridge (all-constant features)
  /// Fewest valid points accepted: max(min_points, d + 1). 32 by default.
  int min_points = 32;
};

/** \brief Number of values of the vectorised log-covariance: d(d+1)/2.
  * \param[in] d number of features
  */
constexpr int covarianceVectorSize(int d) { return d * (d + 1) / 2; }

/** \brief Sample covariance (1/(N-1)) of the rows, in double, two-pass, symmetrised.
  * \param[in] features N x d matrix, one row per point (float; covarianceMatrixD: double)
  * \throws std::invalid_argument when N < 2 or d < 1
  */
Eigen::MatrixXd covarianceMatrix(const Eigen::Ref<const Eigen::MatrixXf>& features);
Eigen::MatrixXd covarianceMatrixD(const Eigen::Ref<const Eigen::MatrixXd>& features);

/** \brief C + eps I with eps = max(relative_eps trace(C)/d, absolute_eps); symmetrises first.
  * \param[in] covariance d x d matrix C
  * \param[in] options relative_eps and absolute_eps
  * \throws std::invalid_argument for a non-square or non-finite matrix
  */
Eigen::MatrixXd regularizeCovariance(
    const Eigen::MatrixXd& covariance,
    const CovarianceMatrixOptions& options = CovarianceMatrixOptions());

/** \brief log of a symmetric positive-definite matrix by symmetric eigen-decomposition.
  * \param[in] spd symmetric positive-definite matrix (regularise first)
  * \throws std::invalid_argument if the matrix is not square, not finite, or has an eigenvalue <= 0
  */
Eigen::MatrixXd logSpd(const Eigen::MatrixXd& spd);

/** \brief Upper triangle, row by row, off-diagonals times sqrt(2) (file comment).
  * \param[in] symmetric d x d symmetric matrix
  */
Eigen::VectorXd vectorizeSymmetric(const Eigen::MatrixXd& symmetric);
/** \brief Inverse of vectorizeSymmetric.
  * \param[in] v d(d+1)/2 values
  * \throws std::invalid_argument if the length is not d(d+1)/2
  */
Eigen::MatrixXd unvectorizeSymmetric(const Eigen::VectorXd& v);

/** \brief ||log A - log B||_F, the log-Euclidean distance. Throws as logSpd.
  * \param[in] a symmetric positive-definite matrix (regularise first if it may be singular)
  * \param[in] b symmetric positive-definite matrix of the same size
  */
double logEuclideanDistance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/** \brief Outcome of a descriptor computation from a feature matrix. */
struct LogCovarianceResult {
  Eigen::VectorXf descriptor;  ///< d(d+1)/2 values; all NaN on failure
  Eigen::MatrixXd covariance;  ///< raw covariance (before the ridge); empty on failure
  int num_points = 0;          ///< rows that were finite in every feature
  std::string failure_reason;  ///< empty on success
  bool ok() const { return failure_reason.empty(); }
};

/** \brief Full chain: drops rows with any non-finite value, fails (all-NaN descriptor,
  * reason set) with fewer than max(min_points, d + 1) rows left, else covariance -> ridge
  * -> log -> vectorise.
  * \param[in] features N x d feature matrix, one row per point
  * \param[in] options ridge and minimum point count
  */
LogCovarianceResult logCovarianceDescriptor(
    const Eigen::Ref<const Eigen::MatrixXf>& features,
    const CovarianceMatrixOptions& options = CovarianceMatrixOptions());

}  // namespace kdes
