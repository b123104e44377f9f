#pragma once
// Linear SVM over liblinear (Fan et al., JMLR 2008), trained straight from a dense float
// matrix (no text round trip).
//
// Default = the package's classifier (liblinear -s 1 -c 10, no bias): L2-regularised
// L2-loss SVM solved in the dual, one-vs-rest for more than two classes:
//   min_w  1/2 ||w_c||^2 + C sum_i max(0, 1 - y_ic w_c . x_i)^2   for every class c,
// decision value of class c: w_c . x (+ w_c,bias * bias when a bias is used), predicted
// class = argmax (for two classes liblinear keeps one w: d > 0 -> first label).
// Other liblinear classification solvers are selectable by their -s number.
//
// Implementation (LinearSVMParams::implementation):
//   InPlace    kdes's own dual coordinate descent (learning/dual_cd_svm.h) for -s 1 and
//              -s 3: the same problem, algorithm, stopping rule and random orders (the
//              C library's rand() after srand(rand_seed), samples grouped by class) as
//              liblinear, trained on the float32 matrix where it is (no copy: memory =
//              the features + the weights), classes one after another.
//   InPlaceParallel  the same solver with per-class seeded orders, classes in parallel
//              (`threads`), identical for any thread count; weights agree with
//              liblinear's within the stopping tolerance, not along its path.
//   Liblinear  the library itself (any solver): the matrix is converted to its sparse
//              nodes first (below), one class after another, rand() seeded as liblinear-train.
// Model files record which one trained them ("implementation"); both predict the same way.
//
// Samples are the COLUMNS of a dim x N matrix (the layout of LocalDescriptors and of
// EMK features). Liblinear: exact zeros are not stored (its sparse format), so memory is
// about 16 bytes per non-zero value: 5000 x 14000 dense features take about 1.1 GB while
// training. InPlace: nothing beyond the weights (dim x classes doubles) and a few
// doubles per sample.
//
// Determinism: the dual solvers draw a random permutation with the C library's rand();
// fit() calls srand(rand_seed) first (default 1, the state liblinear-train starts in, so
// results match the command-line tools). The libraries' global state (rand, the print
// hook) is guarded by a process-wide mutex: fits on several threads run one at a time.
//
// Printing: liblinear's messages are captured into the TrainingReport (and echoed to
// stderr only when verbose); "reaching max number of iterations" sets converged = false.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace kdes::learning {

class SampleBlocks;
struct DualCDStats;

/// \brief liblinear's classification solvers, numbered as its -s option.
enum class LinearSolver : int {
  L2R_LR = 0,               ///< L2-regularised logistic regression (primal)
  L2R_L2LOSS_SVC_DUAL = 1,  ///< L2-regularised L2-loss SVM, dual (default, package)
  L2R_L2LOSS_SVC = 2,       ///< L2-regularised L2-loss SVM, primal
  L2R_L1LOSS_SVC_DUAL = 3,  ///< L2-regularised L1-loss (hinge) SVM, dual
  MCSVM_CS = 4,             ///< Crammer-Singer multi-class SVM
  L1R_L2LOSS_SVC = 5,       ///< L1-regularised L2-loss SVM
  L1R_LR = 6,               ///< L1-regularised logistic regression
  L2R_LR_DUAL = 7,          ///< L2-regularised logistic regression, dual
};

/// \brief Who solves the problem (see the header comment); recorded in model files.
enum class LinearImplementation : int {
  Liblinear = 0,  ///< liblinear itself ("liblinear")
  InPlace = 1,    ///< kdes's dual coordinate descent on the float matrix, liblinear's orders ("in-place")
  InPlaceParallel = 2,  ///< the same, per-class orders, classes in parallel ("in-place-parallel")
  /// Dual coordinate descent over blocks of samples read as it goes ("out-of-core";
  /// LinearSVM::fitBlocks, learning/blocked_dual_cd_svm.h): chosen by a memory budget, not
  /// by fit().
  OutOfCore = 3,
};
/// \brief The name of an implementation as model files and the CLI spell it.
/// \return "liblinear", "in-place", "in-place-parallel" or "out-of-core".
/// \throws std::invalid_argument for a value outside the enum.
std::string linearImplementationName(LinearImplementation impl);
/// \brief The inverse of linearImplementationName().
/// \throws std::invalid_argument for any other name, listing the known ones.
LinearImplementation parseLinearImplementation(const std::string& name);

/// \brief What the solver said while training (liblinear's or libsvm's captured output, or
/// the in-place solver's lines in liblinear's wording).
struct TrainingReport {
  bool converged = true;              ///< false when a solver hit its iteration limit
  std::vector<std::string> warnings;  ///< the warning lines printed by the library
  std::string log;                    ///< everything it printed
};

/// \brief Configuration of a LinearSVM (what the user chooses; the defaults are the package's).
struct LinearSVMParams {
  LinearSolver solver = LinearSolver::L2R_L2LOSS_SVC_DUAL;  ///< package: -s 1
  double C = 10;                                            ///< package: -c 10
  double bias = -1;  ///< < 0: no bias term (package); >= 0: liblinear -B bias
  double eps = 0;    ///< stopping tolerance; 0 = liblinear-train's default for the solver
  unsigned rand_seed = 1;
  bool verbose = false;  ///< echo liblinear's output to stderr
  /// Default InPlace: liblinear's answer (its path, to rounding) on the float matrix in place.
  LinearImplementation implementation = LinearImplementation::InPlace;
  int threads = 0;  ///< InPlaceParallel: classes solved at once (0 = OpenMP's default); results do not depend on it
};

/// \brief What a LinearSVM learns (saved in model files by learning::saveLinearSVM).
struct LinearSVMModel {
  /// (dim + 1 if bias) x nr_w weights, liblinear's w laid out as W(feature, class column).
  Eigen::MatrixXd W;
  /// liblinear's label order: column j of W belongs to labels[j]; with two classes (and
  /// not Crammer-Singer) W has one column, for labels[0] against labels[1].
  std::vector<int> labels;
  double bias = -1;
  int dim = 0;  ///< number of input features
};

/// \brief Multi-class linear SVM on the columns of a dense float matrix (see the header comment).
///
/// Thread-safety: const members (predict, decisionValues, classes, model) may be called from
/// several threads at once; fit() and setModel() modify the object. Fits on different
/// objects may run on several threads; the liblinear implementation serialises them on a
/// process-wide lock (its print hook and rand() are global), the in-place ones do not.
class LinearSVM {
 public:
  /// \throws std::invalid_argument for an unknown solver or implementation, C <= 0,
  /// eps < 0, or an in-place implementation with a solver other than -s 1 or -s 3.
  explicit LinearSVM(LinearSVMParams params = {});
  const LinearSVMParams& params() const { return params_; }

  /// \brief Trains on every column of X (replacing any model).
  /// \param X       dim x N features, one sample per column; not copied by the in-place
  ///                implementations, converted to sparse nodes (about 16 bytes per non-zero)
  ///                by the liblinear one.
  /// \param labels  N class labels, at least two distinct values (any integers).
  /// \return the training report, also kept in report() (valid until the next fit()).
  /// \throws std::invalid_argument for mismatched sizes, no samples, NaN/Inf, a single
  ///         class, or parameters liblinear rejects (its message quoted);
  ///         std::runtime_error when liblinear's train() fails.
  const TrainingReport& fit(const Eigen::MatrixXf& X, const std::vector<int>& labels);
  /// \brief The same on the samples X.col(columns[i]) only (labels[i] is column columns[i]'s);
  /// the in-place implementations read them where they are.
  /// \throws as fit(X, labels), and std::invalid_argument for a column index outside X.
  const TrainingReport& fit(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns,
                            const std::vector<int>& labels);

  /// \brief Trains on samples delivered block by block (a design matrix that does not fit in
  /// memory): the problem of -s 1 or -s 3 by trainDualCDBlocked (learning/blocked_dual_cd_svm.h,
  /// its own seeded orders, classes in parallel on `threads`); the implementation becomes
  /// OutOfCore (so the model file records "out-of-core"). Labels and their order as fit().
  /// \param blocks  the samples; labels[i] is sample i's.
  /// \throws std::invalid_argument for the Liblinear implementation's other solvers (only -s 1
  ///         and -s 3), mismatched sizes, a single class, or what trainDualCDBlocked rejects.
  const TrainingReport& fitBlocks(SampleBlocks& blocks, const std::vector<int>& labels);

  /// \brief Whether a model is installed (by fit() or setModel()).
  bool isFitted() const { return !model_.labels.empty(); }
  /// \brief The learned model. \throws std::logic_error when not fitted.
  const LinearSVMModel& model() const;
  /// \brief Installs a learned model (e.g. loaded from a file).
  /// \throws std::invalid_argument when W's shape does not fit the labels, dim and bias.
  void setModel(LinearSVMModel model);
  /// \brief The report of the last fit() (empty after setModel() alone).
  const TrainingReport& report() const { return report_; }

  /// \brief Distinct class labels, ascending: the row order of decisionValues().
  /// \throws std::logic_error when not fitted.
  std::vector<int> classes() const;
  /// \brief Decision value of every class for every column of X.
  /// \param X  dim x N features (dim as trained).
  /// \return classes().size() x N, rows in classes() order; with two classes row 0 is
  ///         w . x and row 1 its negation (liblinear's single w).
  /// \throws std::logic_error when not fitted; std::invalid_argument on a dimension mismatch.
  Eigen::MatrixXd decisionValues(const Eigen::MatrixXf& X) const;
  /// \brief The same for the columns X.col(columns[i]) only (read where they are).
  /// \throws as decisionValues(X), and std::invalid_argument for a column outside X.
  Eigen::MatrixXd decisionValues(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns) const;
  /// \brief Predicted label of every column of X, by liblinear's rule (two classes: decision
  /// value > 0 gives labels[0]; otherwise the first class of largest decision value).
  /// \throws as decisionValues().
  std::vector<int> predict(const Eigen::MatrixXf& X) const;

 private:
  const TrainingReport& fitInPlace(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns,
                                   const std::vector<int>& labels);
  /// Installs W (trained on classes in `order`) and the report of the dual solver's stats.
  const TrainingReport& finishDual(Eigen::MatrixXd W, const std::vector<int>& order, int dim,
                                   const std::vector<DualCDStats>& stats, int max_iter);

  LinearSVMParams params_;
  LinearSVMModel model_;
  TrainingReport report_;
};

/// \brief liblinear-train's default stopping tolerance for a solver (0.01 or 0.1).
double defaultLinearEps(LinearSolver solver);

}  // namespace kdes::learning
