#pragma once
// Principal component analysis of pooled features (IROS 2011: the 14000-dim EMK feature
// can be reduced to about 1000 dims before the linear SVM).
//
// Samples are the columns of a D x N matrix X. With mean mu and centred samples
// X_c = X - mu 1^T, the components are the top k eigenvectors u_1..u_k of the covariance
// X_c X_c^T / (N - 1) (eigenvalues lambda_1 >= ... >= lambda_k, the explained variances),
// and transform(x) = U^T (x - mu) (divided elementwise by sqrt(lambda) when whitening).
// When D > N the N x N Gram matrix X_c^T X_c = V S^2 V^T is decomposed instead and
// U = X_c V S^-1, which gives the same components at O(N^2 D + N^3) cost. Everything is
// computed in double. Sign convention: each component's entry of largest magnitude is
// positive, so the result is deterministic.
#include <Eigen/Core>

namespace kdes::pooling {

/// \brief Configuration of PCA.
struct PCAParams {
  int num_components = 1000;  ///< k; must be <= min(D, N - 1)
  bool whiten = false;        ///< divide each output by sqrt(lambda)
};

/// \brief What PCA learns (saved in model files by pooling::savePCA).
struct PCAModel {
  Eigen::VectorXf mean;                ///< D
  Eigen::MatrixXf components;          ///< D x k, orthonormal columns, by decreasing variance
  Eigen::VectorXd explained_variance;  ///< k eigenvalues of the covariance
};

/// \brief Principal component analysis of the columns of a matrix (see the header
/// comment). Const members are safe to call from several threads.
class PCA {
 public:
  explicit PCA(PCAParams params = {}) : params_(params) {}
  const PCAParams& params() const { return params_; }

  /// \brief Learns the mean and the top num_components components of X (D x N, N >= 2).
  /// \throws std::invalid_argument when k is out of range (k <= min(D, N - 1)), X holds
  ///         NaN/Inf, or (D > N) the data has rank below k; std::runtime_error when the
  ///         eigendecomposition fails.
  void fit(const Eigen::MatrixXf& X);
  /// \brief Installs a learned model.
  /// \throws std::invalid_argument when the model's shapes do not match params().
  void setModel(PCAModel model);
  bool isFitted() const { return model_.components.cols() > 0; }
  /// \brief The learned model. \throws std::logic_error when not fitted.
  const PCAModel& model() const;
  /// \brief D (0 when not fitted).
  int inputDim() const { return static_cast<int>(model_.mean.size()); }
  /// \brief k (0 when not fitted).
  int outputDim() const { return static_cast<int>(model_.components.cols()); }

  /// \brief k x N projections of the columns of X (D x N), in float.
  /// \throws std::logic_error when not fitted; std::invalid_argument when X has not D rows.
  Eigen::MatrixXf transform(const Eigen::MatrixXf& X) const;

 private:
  PCAParams params_;
  PCAModel model_;
};

}  // namespace kdes::pooling
