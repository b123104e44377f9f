#pragma once
// Accuracy, per-class accuracy (recall) and confusion matrices, and mean +- standard
// deviation over trials.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace kdes::eval {

/// \brief A confusion matrix over named classes.
struct Confusion {
  std::vector<std::string> classes;  ///< row/column order
  Eigen::MatrixXi counts;            ///< counts(true, predicted)

  /// \brief Overall accuracy.
  double accuracy() const;                  ///< trace / total (0 when empty)
  /// \brief Per-class accuracy (recall), in `classes` order.
  std::vector<double> perClassAccuracy() const;  ///< diagonal / row sum (NaN for empty rows)
  /// \brief Number of samples counted.
  int total() const { return counts.sum(); }
};

/// \brief Confusion over `classes` of truth vs prediction.
/// \param classes row/column order.
/// \param truth true label per sample.
/// \param predicted predicted label per sample (same size as truth).
/// \return the counts.
/// \throws std::invalid_argument when the sizes differ or a label is not in `classes`
/// (labels not in `classes` throw).
Confusion confusion(const std::vector<std::string>& classes, const std::vector<std::string>& truth,
                    const std::vector<std::string>& predicted);

/// \brief Mean and standard deviation of a list of values (e.g. accuracies over trials).
struct MeanSd {
  double mean = 0, sd = 0;  ///< sd: sample standard deviation (n - 1), 0 for one value
  /// \brief Number of values.
  int n = 0;
};
/// \brief Mean and sample standard deviation (n - 1; 0 for one value) of `values`.
MeanSd meanSd(const std::vector<double>& values);

}  // namespace kdes::eval
