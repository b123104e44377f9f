#pragma once
// Kernel SVM over libsvm (Chang and Lin, ACM TIST 2011): C-SVC with an RBF kernel
// k(x, y) = exp(-gamma ||x - y||^2) by default (the covariance-descriptor classifier of
// Fehr et al. 2014), one-vs-one for more than two classes, optional Platt probability
// estimates, and k-fold cross-validation over a (C, gamma) grid with seeded folds.
//
// Samples are the COLUMNS of a dim x N matrix. Exact zeros are not stored (libsvm's
// sparse nodes), which does not change any kernel value.
//
// The learned model is copied out of libsvm into plain matrices (support vectors in
// double, coefficients, rho, probability A/B), so it can be saved exactly and a loaded
// model gives bit-identical decisions; prediction rebuilds libsvm's svm_model view of it
// and calls libsvm's own svm_predict_values / svm_predict_probability.
//
// Determinism: libsvm uses the C library's rand() only for probability estimates (an
// internal 5-fold CV) and its own CV; fit() calls srand(rand_seed) first, and our grid
// search builds its own folds, so everything is repeatable. libsvm's printing is
// captured into a TrainingReport (stderr only when verbose); "reaching max number of
// iterations" sets converged = false.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "kdes/learning/linear_svm.h"  // TrainingReport

namespace kdes::learning {

/// \brief libsvm's kernels, numbered as its -t option.
enum class KernelType : int {
  Linear = 0,
  Polynomial = 1,
  RBF = 2,
  Sigmoid = 3
};  ///< libsvm -t numbers

/// \brief Configuration of a KernelSVM (libsvm's C-SVC options).
struct KernelSVMParams {
  KernelType kernel = KernelType::RBF;
  double C = 1;              ///< libsvm -c
  double gamma = 0;          ///< libsvm -g; 0 = 1 / dim (libsvm's default)
  int degree = 3;            ///< polynomial degree
  double coef0 = 0;          ///< polynomial / sigmoid offset
  bool probability = false;  ///< train Platt probability estimates (-b 1)
  double cache_mb = 100;     ///< kernel cache
  double eps = 1e-3;         ///< stopping tolerance (libsvm default)
  bool shrinking = true;
  unsigned rand_seed = 1;
  bool verbose = false;
};

/// \brief What a KernelSVM learns (saved in model files by learning::saveKernelSVM):
/// libsvm's svm_model by value.
struct KernelSVMModel {
  KernelType kernel = KernelType::RBF;
  double gamma = 0;  ///< the gamma actually used (1/dim resolved)
  int degree = 3;
  double coef0 = 0;
  int dim = 0;
  Eigen::MatrixXd support_vectors;   ///< dim x l
  Eigen::MatrixXd sv_coef;           ///< (nr_class - 1) x l
  std::vector<double> rho;           ///< nr_class (nr_class - 1) / 2
  std::vector<double> probA, probB;  ///< empty without probability estimates
  std::vector<int> labels;           ///< libsvm's label order
  std::vector<int> nSV;              ///< support vectors per class (sum = l)
};

/// \brief C-SVC kernel SVM over libsvm on the columns of a dense float matrix (see the
/// header comment).
///
/// Thread-safety: const members may be called from several threads at once (prediction
/// runs in parallel over the columns with OpenMP); fit() and setModel() modify the object.
/// Copies share the immutable libsvm view of the model. fit() holds a process-wide lock
/// while libsvm trains (its print hook and rand() are global).
class KernelSVM {
 public:
  /// \throws std::invalid_argument for C <= 0, gamma < 0 or an unknown kernel type.
  explicit KernelSVM(KernelSVMParams params = {});
  const KernelSVMParams& params() const { return params_; }

  /// \brief Trains on every column of X (replacing any model).
  /// \param X       dim x N features, one sample per column (converted to libsvm's sparse
  ///                nodes, about 16 bytes per non-zero, while training).
  /// \param labels  N class labels, at least two distinct values.
  /// \return the training report, also kept in report().
  /// \throws std::invalid_argument for mismatched sizes, no samples, NaN/Inf, a single
  ///         class, or parameters libsvm rejects (its message quoted);
  ///         std::runtime_error when svm_train() fails.
  const TrainingReport& fit(const Eigen::MatrixXf& X, const std::vector<int>& labels);
  /// \brief Whether a model is installed (by fit() or setModel()).
  bool isFitted() const { return view_ != nullptr; }
  /// \brief The learned model. \throws std::logic_error when not fitted.
  const KernelSVMModel& model() const;
  /// \brief Installs a learned model (e.g. loaded from a file); its kernel, gamma, degree
  /// and coef0 replace those of params() for prediction.
  /// \throws std::invalid_argument when its sizes are inconsistent.
  void setModel(KernelSVMModel model);
  /// \brief The report of the last fit() (empty after setModel() alone).
  const TrainingReport& report() const { return report_; }

  /// \brief Distinct class labels, ascending. \throws std::logic_error when not fitted.
  std::vector<int> classes() const;
  /// \brief libsvm's pairwise decision values.
  /// \param X  dim x N features (dim as trained).
  /// \return (nr_class (nr_class - 1) / 2) x N, pairs in libsvm's order over
  ///         model().labels: (0,1), (0,2), ..., (1,2), ...
  /// \throws std::logic_error when not fitted; std::invalid_argument on a dimension mismatch.
  Eigen::MatrixXd decisionValues(const Eigen::MatrixXf& X) const;
  /// \brief Predicted label of every column of X (libsvm's one-vs-one vote).
  /// \throws as decisionValues().
  std::vector<int> predict(const Eigen::MatrixXf& X) const;
  /// \brief Platt class probabilities of every column of X.
  /// \return classes().size() x N, rows in classes() order, each column summing to 1.
  /// \throws std::logic_error when the model has no probability estimates (fit with
  ///         probability = true); otherwise as decisionValues().
  Eigen::MatrixXd predictProbability(const Eigen::MatrixXf& X) const;

  struct LibsvmView;  // libsvm's svm_model pointing into model_ (implementation detail)

 private:
  KernelSVMParams params_;
  KernelSVMModel model_;
  TrainingReport report_;
  std::shared_ptr<const LibsvmView> view_;
};

/// \brief Fold of every sample (0..folds-1): per class, a seeded shuffle dealt round-robin,
/// so every fold has about the same share of each class.
/// \param labels  one class label per sample.
/// \param folds   at least 2 and at most labels.size().
/// \param seed    class c is shuffled with core::deriveSeed(seed, c).
/// \return labels.size() fold numbers.
/// \throws std::invalid_argument when folds is out of range.
std::vector<int> stratifiedFolds(const std::vector<int>& labels, int folds, std::uint64_t seed);

/// \brief A seeded, class-stratified subsample of at most max_samples of the samples (the
/// subset a (C, gamma) grid search runs on when the training set is large).
///
/// With K classes of n_c samples (N in all) and M = max_samples < N: every class keeps one
/// sample, and the other M - K places are shared in proportion to n_c - 1 (largest
/// remainder: floor(R (n_c - 1) / (N - K)) each, R = M - K, then one more to the classes of
/// the largest fractional parts, ties to the earlier class in ascending label order).
/// Each class's samples are chosen by a seeded shuffle (class c, in ascending label order,
/// with core::deriveSeed(core::deriveSeed(seed, S), c), S a constant keeping the stream
/// apart from stratifiedFolds' seeds); the result is ascending. Pure function of (labels, max_samples, seed).
/// \param labels       one class label per sample.
/// \param max_samples  the largest subsample; 0, or at least labels.size(), keeps every sample.
/// \param seed         the subsample's seed.
/// \return ascending sample indices: 0..N-1 when nothing is dropped.
/// \throws std::invalid_argument when 0 < max_samples < the number of classes.
std::vector<int> stratifiedSubsample(const std::vector<int>& labels, std::size_t max_samples,
                                     std::uint64_t seed);

/// \brief The cross-validated accuracies of a (C, gamma) grid and its best pair.
struct GridSearchResult {
  std::vector<double> Cs, gammas;
  Eigen::MatrixXd accuracy;  ///< Cs.size() x gammas.size(), cross-validated accuracy in [0, 1]
  double best_C = 0, best_gamma = 0, best_accuracy = 0;  ///< first best in C-major order
  int non_converged_fits = 0;  ///< fold fits that hit libsvm's iteration limit
};

/// \brief k-fold cross-validation of `base` over every (C, gamma) (base's C, gamma and
/// probability ignored).
/// \param X            dim x N features, one sample per column.
/// \param labels       N class labels, at least two distinct.
/// \param base         every other parameter of the fits.
/// \param Cs           the grid's C values, each > 0.
/// \param gammas       the grid's gamma values, each > 0.
/// \param folds        number of folds: stratifiedFolds(labels, folds, seed).
/// \param seed         the folds' seed.
/// \param num_threads  fold fits run in parallel (0 = all threads); the result does not
///                     depend on the thread count.
/// \return every pair's accuracy and the first best pair in C-major order.
/// \throws std::invalid_argument for bad input as KernelSVM::fit, an empty grid or a value
///         <= 0, folds out of range (stratifiedFolds), and any fold fit's failure (its
///         message quoted).
GridSearchResult crossValidateGrid(const Eigen::MatrixXf& X, const std::vector<int>& labels,
                                   const KernelSVMParams& base, const std::vector<double>& Cs,
                                   const std::vector<double>& gammas, int folds = 5,
                                   std::uint64_t seed = 0, int num_threads = 0);

}  // namespace kdes::learning
