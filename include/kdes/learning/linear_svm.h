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

/// liblinear's classification solvers, numbered as its -s option.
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

/// Who solves the problem (see above).
enum class LinearImplementation : int {
  Liblinear = 0,  ///< liblinear itself ("liblinear")
  InPlace = 1,    ///< kdes's dual coordinate descent on the float matrix, liblinear's orders ("in-place")
  InPlaceParallel = 2,  ///< the same, per-class orders, classes in parallel ("in-place-parallel")
};
/// "liblinear" / "in-place" / "in-place-parallel".
std::string linearImplementationName(LinearImplementation impl);
/// The inverse; throws std::invalid_argument naming the known ones.
LinearImplementation parseLinearImplementation(const std::string& name);

/// What the libraries said while training.
struct TrainingReport {
  bool converged = true;              ///< false when a solver hit its iteration limit
  std::vector<std::string> warnings;  ///< the warning lines printed by the library
  std::string log;                    ///< everything it printed
};

/// Configuration.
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

/// What is learned (saved in model files).
struct LinearSVMModel {
  /// (dim + 1 if bias) x nr_w weights, liblinear's w laid out as W(feature, class column).
  Eigen::MatrixXd W;
  /// liblinear's label order: column j of W belongs to labels[j]; with two classes (and
  /// not Crammer-Singer) W has one column, for labels[0] against labels[1].
  std::vector<int> labels;
  double bias = -1;
  int dim = 0;  ///< number of input features
};

class LinearSVM {
 public:
  explicit LinearSVM(LinearSVMParams params = {});
  const LinearSVMParams& params() const { return params_; }

  /// X: dim x N, labels: N class labels (at least two distinct). Throws
  /// std::invalid_argument for mismatched sizes, NaN/Inf, a single class, or parameters
  /// liblinear rejects (its message quoted).
  const TrainingReport& fit(const Eigen::MatrixXf& X, const std::vector<int>& labels);
  /// The same on the samples X.col(columns[i]) only (labels[i] is column columns[i]'s);
  /// the InPlace implementation reads them where they are.
  const TrainingReport& fit(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns,
                            const std::vector<int>& labels);

  bool isFitted() const { return !model_.labels.empty(); }
  const LinearSVMModel& model() const;
  /// Installs a learned model; throws std::invalid_argument on inconsistent shapes.
  void setModel(LinearSVMModel model);
  const TrainingReport& report() const { return report_; }

  /// Distinct class labels, ascending: the row order of decisionValues().
  std::vector<int> classes() const;
  /// Decision value of every class (rows in classes() order) for every column of X.
  Eigen::MatrixXd decisionValues(const Eigen::MatrixXf& X) const;
  /// The same for the columns X.col(columns[i]) only (read where they are).
  Eigen::MatrixXd decisionValues(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns) const;
  /// liblinear's prediction rule.
  std::vector<int> predict(const Eigen::MatrixXf& X) const;

 private:
  const TrainingReport& fitInPlace(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns,
                                   const std::vector<int>& labels);

  LinearSVMParams params_;
  LinearSVMModel model_;
  TrainingReport report_;
};

/// liblinear-train's default stopping tolerance for a solver.
double defaultLinearEps(LinearSolver solver);

}  // namespace kdes::learning
