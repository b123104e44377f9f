#pragma once
// Per-feature affine scaling fitted on training data, for kernel SVMs whose RBF kernel
// is sensitive to feature ranges:
//   MinMax:       y = lower + (x - min) (upper - lower) / (max - min)   (svm-scale's rule,
//                 default range [-1, 1])
//   Standardize:  y = (x - mean) / sd   (sd with 1/(N - 1))
// A constant training feature maps to 0 (svm-scale leaves it out, which is 0 as well).
// Samples are the columns of a dim x N matrix. Linear SVMs on EMK features use the power
// transform instead (kdes/pooling/emk.h).
#include <Eigen/Core>

namespace kdes::learning {

/// \brief The scaling rule (see the header comment).
enum class ScalingMode { MinMax, Standardize };

/// \brief Configuration of a FeatureScaler.
struct FeatureScalerParams {
  ScalingMode mode = ScalingMode::MinMax;
  double lower = -1, upper = 1;  ///< MinMax output range
};

/// \brief What a FeatureScaler learns: y = x * scale + shift, per feature (saved in model files).
struct FeatureScalerModel {
  Eigen::VectorXd scale, shift;
};

/// \brief Per-feature affine scaling learned from training samples. Const members are safe
/// to call from several threads.
class FeatureScaler {
 public:
  /// \throws std::invalid_argument for MinMax with upper <= lower.
  explicit FeatureScaler(FeatureScalerParams params = {});
  const FeatureScalerParams& params() const { return params_; }
  /// \brief Learns scale and shift of every feature (row) from the samples (columns) of X,
  /// in double precision.
  /// \throws std::invalid_argument for empty or non-finite data.
  void fit(const Eigen::MatrixXf& X);
  /// \brief Installs a learned model. \throws std::invalid_argument when scale and shift are
  /// empty or of different sizes.
  void setModel(FeatureScalerModel model);
  bool isFitted() const { return model_.scale.size() > 0; }
  /// \brief The learned model. \throws std::logic_error when not fitted.
  const FeatureScalerModel& model() const;
  /// \brief The scaled samples: dim x N in, dim x N out (computed in double, returned as float).
  /// \throws std::logic_error when not fitted; std::invalid_argument on a dimension mismatch.
  Eigen::MatrixXf transform(const Eigen::MatrixXf& X) const;

 private:
  FeatureScalerParams params_;
  FeatureScalerModel model_;
};

}  // namespace kdes::learning
