// LinearSVM over liblinear (see linear_svm.h).
#include "kdes/learning/linear_svm.h"

#include <linear.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "kdes/learning/blocked_dual_cd_svm.h"
#include "kdes/learning/dual_cd_svm.h"
#include "library_calls.h"
#include "sparse_nodes.h"
#include "training_input.h"

namespace kdes::learning {

std::string linearImplementationName(LinearImplementation impl) {
  switch (impl) {
    case LinearImplementation::Liblinear:
      return "liblinear";
    case LinearImplementation::InPlace:
      return "in-place";
    case LinearImplementation::InPlaceParallel:
      return "in-place-parallel";
    case LinearImplementation::OutOfCore:
      return "out-of-core";
  }
  throw std::invalid_argument("unknown linear SVM implementation " + std::to_string(static_cast<int>(impl)));
}

LinearImplementation parseLinearImplementation(const std::string& name) {
  if (name == "liblinear") return LinearImplementation::Liblinear;
  if (name == "in-place") return LinearImplementation::InPlace;
  if (name == "in-place-parallel") return LinearImplementation::InPlaceParallel;
  if (name == "out-of-core") return LinearImplementation::OutOfCore;
  throw std::invalid_argument("linear SVM implementation \"" + name +
                              "\" is not one this kdes has (liblinear, in-place, in-place-parallel, out-of-core)");
}

double defaultLinearEps(LinearSolver solver) {
  switch (solver) {  // liblinear-train's defaults (train.c, liblinear 2.x)
    case LinearSolver::L2R_LR:
    case LinearSolver::L2R_L2LOSS_SVC:
    case LinearSolver::L1R_L2LOSS_SVC:
    case LinearSolver::L1R_LR:
      return 0.01;
    case LinearSolver::L2R_L2LOSS_SVC_DUAL:
    case LinearSolver::L2R_L1LOSS_SVC_DUAL:
    case LinearSolver::MCSVM_CS:
    case LinearSolver::L2R_LR_DUAL:
      return 0.1;
  }
  return 0.1;
}

LinearSVM::LinearSVM(LinearSVMParams params) : params_(params) {
  const int s = static_cast<int>(params_.solver);
  if (s < 0 || s > 7)
    throw std::invalid_argument("LinearSVM: unknown solver -s " + std::to_string(s));
  if (!(params_.C > 0))
    throw std::invalid_argument("LinearSVM: C must be > 0, got " + std::to_string(params_.C));
  if (params_.eps < 0) throw std::invalid_argument("LinearSVM: eps must be >= 0");
  if (params_.implementation != LinearImplementation::Liblinear &&
      params_.implementation != LinearImplementation::InPlace &&
      params_.implementation != LinearImplementation::InPlaceParallel &&
      params_.implementation != LinearImplementation::OutOfCore)
    throw std::invalid_argument("LinearSVM: unknown implementation " +
                                std::to_string(static_cast<int>(params_.implementation)));
  if (params_.implementation != LinearImplementation::Liblinear &&
      params_.solver != LinearSolver::L2R_L2LOSS_SVC_DUAL && params_.solver != LinearSolver::L2R_L1LOSS_SVC_DUAL)
    throw std::invalid_argument("LinearSVM: the in-place implementation solves -s 1 and -s 3 only, not -s " +
                                std::to_string(s) + " (use the liblinear implementation)");
}

const TrainingReport& LinearSVM::fit(const Eigen::MatrixXf& X, const std::vector<int>& labels) {
  return fit(X, detail::allColumns(X), labels);
}

const TrainingReport& LinearSVM::fit(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns,
                                     const std::vector<int>& labels) {
  detail::checkTrainingData("LinearSVM::fit", X, columns, labels);
  if (params_.implementation == LinearImplementation::OutOfCore)
    throw std::invalid_argument("LinearSVM::fit: the out-of-core implementation trains on blocks (fitBlocks)");
  if (params_.implementation != LinearImplementation::Liblinear) return fitInPlace(X, columns, labels);
  std::vector<feature_node> nodes;
  std::vector<feature_node*> rows;
  detail::denseToNodes(X, params_.bias, nodes, rows, &columns);
  std::vector<double> y(labels.begin(), labels.end());

  problem prob{};
  prob.l = static_cast<int>(columns.size());
  prob.n = static_cast<int>(X.rows()) + (params_.bias >= 0 ? 1 : 0);
  prob.y = y.data();
  prob.x = rows.data();
  prob.bias = params_.bias;

  parameter param{};
  param.solver_type = static_cast<int>(params_.solver);
  param.eps = params_.eps > 0 ? params_.eps : defaultLinearEps(params_.solver);
  param.C = params_.C;
  param.nr_weight = 0;
  param.weight_label = nullptr;
  param.weight = nullptr;
  param.p = 0.1;
  param.init_sol = nullptr;

  if (const char* err = check_parameter(&prob, &param))
    throw std::invalid_argument(std::string("LinearSVM: liblinear rejects the parameters: ") + err);

  LinearSVMModel m;
  auto train_liblinear = [&] {  // copies liblinear's weights out before freeing its model
    ::model* trained = ::train(&prob, &param);
    if (!trained) throw std::runtime_error("LinearSVM: liblinear train() failed");
    const int nr_class = trained->nr_class;
    const int nr_w = (nr_class == 2 && param.solver_type != MCSVM_CS) ? 1 : nr_class;
    const int n = prob.n;
    m.W.resize(n, nr_w);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < nr_w; ++j) m.W(i, j) = trained->w[static_cast<std::size_t>(i) * nr_w + j];
    m.labels.assign(trained->label, trained->label + nr_class);
    m.bias = params_.bias;
    m.dim = static_cast<int>(X.rows());
    free_and_destroy_model(&trained);
  };
  TrainingReport report =
      detail::trainLocked(&set_print_string_function, params_.verbose, params_.rand_seed, train_liblinear);
  setModel(std::move(m));
  report_ = std::move(report);
  return report_;
}

namespace {
// liblinear's label order: first occurrence, except that -1 then +1 becomes +1, -1; and
// each label's index in it.
std::vector<int> labelOrder(const std::vector<int>& labels, std::vector<int>& y) {
  std::vector<int> order;
  for (const int l : labels)
    if (std::find(order.begin(), order.end(), l) == order.end()) order.push_back(l);
  if (order.size() == 2 && order[0] == -1 && order[1] == 1) std::swap(order[0], order[1]);
  y.resize(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i)
    y[i] = static_cast<int>(std::find(order.begin(), order.end(), labels[i]) - order.begin());
  return order;
}

DualCDParams dualParams(const LinearSVMParams& p) {
  DualCDParams dp;
  dp.C = p.C;
  dp.eps = p.eps > 0 ? p.eps : defaultLinearEps(p.solver);
  dp.hinge = p.solver == LinearSolver::L2R_L1LOSS_SVC_DUAL;
  dp.bias = p.bias;
  dp.seed = p.rand_seed;
  dp.threads = p.threads;
  return dp;
}
}  // namespace

const TrainingReport& LinearSVM::fitInPlace(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns,
                                            const std::vector<int>& labels) {
  std::vector<int> y;
  const std::vector<int> order = labelOrder(labels, y);
  DualCDParams dp = dualParams(params_);
  dp.order = params_.implementation == LinearImplementation::InPlace ? DualCDOrder::Liblinear : DualCDOrder::PerClass;
  std::vector<DualCDStats> stats;
  Eigen::MatrixXd W = trainDualCD(X, columns, y, static_cast<int>(order.size()), dp, &stats);
  return finishDual(std::move(W), order, static_cast<int>(X.rows()), stats, dp.max_iter);
}

const TrainingReport& LinearSVM::fitBlocks(SampleBlocks& blocks, const std::vector<int>& labels) {
  if (params_.solver != LinearSolver::L2R_L2LOSS_SVC_DUAL && params_.solver != LinearSolver::L2R_L1LOSS_SVC_DUAL)
    throw std::invalid_argument("LinearSVM::fitBlocks: out of core solves -s 1 and -s 3 only, not -s " +
                                std::to_string(static_cast<int>(params_.solver)));
  const std::vector<int> classes = detail::distinctLabels(labels);
  if (classes.size() < 2)
    throw std::invalid_argument("LinearSVM::fitBlocks: need at least two classes, got " + std::to_string(classes.size()));
  std::vector<int> y;
  const std::vector<int> order = labelOrder(labels, y);
  const DualCDParams dp = dualParams(params_);
  std::vector<DualCDStats> stats;
  Eigen::MatrixXd W = trainDualCDBlocked(blocks, y, static_cast<int>(order.size()), dp, &stats);
  params_.implementation = LinearImplementation::OutOfCore;
  return finishDual(std::move(W), order, static_cast<int>(blocks.dim()), stats, dp.max_iter);
}

const TrainingReport& LinearSVM::finishDual(Eigen::MatrixXd W, const std::vector<int>& order, int dim,
                                            const std::vector<DualCDStats>& stats, int max_iter) {
  LinearSVMModel m;
  m.W = std::move(W);
  m.labels = order;
  m.bias = params_.bias;
  m.dim = dim;
  std::string log;
  for (std::size_t c = 0; c < stats.size(); ++c) {
    char line[160];
    std::snprintf(line, sizeof line, "class %zu: optimization finished, #iter = %d, objective value = %.6f, nSV = %d\n",
                  c, stats[c].iterations, stats[c].objective, stats[c].support_vectors);
    log += line;
    if (!stats[c].converged)
      log += "WARNING: class " + std::to_string(c) + ": reaching max number of iterations (" +
             std::to_string(max_iter) + ")\n";
  }
  if (params_.verbose) std::fputs(log.c_str(), stderr);
  TrainingReport report;
  detail::fillReport(log, report);
  setModel(std::move(m));
  report_ = std::move(report);
  return report_;
}

const LinearSVMModel& LinearSVM::model() const {
  if (!isFitted()) throw std::logic_error("LinearSVM: not fitted (call fit() or setModel())");
  return model_;
}

void LinearSVM::setModel(LinearSVMModel m) {
  const Eigen::Index nr_class = static_cast<Eigen::Index>(m.labels.size());
  const Eigen::Index rows = m.dim + (m.bias >= 0 ? 1 : 0);
  const bool two = nr_class == 2 && params_.solver != LinearSolver::MCSVM_CS;
  if (nr_class < 2 || m.W.rows() != rows || m.W.cols() != (two ? 1 : nr_class))
    throw std::invalid_argument("LinearSVM::setModel: weights " + std::to_string(m.W.rows()) +
                                " x " + std::to_string(m.W.cols()) + " do not fit " +
                                std::to_string(nr_class) + " classes of dimension " +
                                std::to_string(m.dim) + (m.bias >= 0 ? " plus bias" : ""));
  model_ = std::move(m);
}

std::vector<int> LinearSVM::classes() const {
  return detail::distinctLabels(model().labels);
}

Eigen::MatrixXd LinearSVM::decisionValues(const Eigen::MatrixXf& X) const {
  return decisionValues(X, detail::allColumns(X));
}

Eigen::MatrixXd LinearSVM::decisionValues(const Eigen::MatrixXf& X, const std::vector<Eigen::Index>& columns) const {
  const LinearSVMModel& m = model();
  if (X.rows() != m.dim)
    throw std::invalid_argument("LinearSVM: features have dimension " + std::to_string(X.rows()) +
                                ", the model " + std::to_string(m.dim));
  for (const Eigen::Index c : columns)
    if (c < 0 || c >= X.cols())
      throw std::invalid_argument("LinearSVM: column " + std::to_string(c) + " is outside the " +
                                  std::to_string(X.cols()) + " columns");
  const auto n = static_cast<Eigen::Index>(columns.size());
  // Raw liblinear decision values (one per W column), as predict_values() computes them.
  Eigen::MatrixXd raw(m.W.cols(), n);
  constexpr Eigen::Index kChunk = 256;  // bounds the double copy of X
  Eigen::MatrixXd chunk;
  for (Eigen::Index c = 0; c < n; c += kChunk) {
    const Eigen::Index len = std::min(kChunk, n - c);
    chunk.resize(X.rows(), len);
    for (Eigen::Index k = 0; k < len; ++k) chunk.col(k) = X.col(columns[static_cast<std::size_t>(c + k)]).cast<double>();
    raw.middleCols(c, len).noalias() = m.W.topRows(m.dim).transpose() * chunk;
  }
  if (m.bias >= 0) raw.colwise() += m.W.row(m.dim).transpose() * m.bias;
  const std::vector<int> cls = classes();
  Eigen::MatrixXd out(static_cast<Eigen::Index>(cls.size()), n);
  for (std::size_t j = 0; j < m.labels.size(); ++j) {
    const auto row = std::lower_bound(cls.begin(), cls.end(), m.labels[j]) - cls.begin();
    if (raw.rows() == 1)
      out.row(row) = (j == 0 ? 1.0 : -1.0) * raw.row(0);
    else
      out.row(row) = raw.row(static_cast<Eigen::Index>(j));
  }
  return out;
}

std::vector<int> LinearSVM::predict(const Eigen::MatrixXf& X) const {
  const LinearSVMModel& m = model();
  const Eigen::MatrixXd dv = decisionValues(X);
  const std::vector<int> cls = classes();
  std::vector<int> out(static_cast<std::size_t>(X.cols()));
  for (Eigen::Index i = 0; i < X.cols(); ++i) {
    if (m.W.cols() == 1) {
      // liblinear: dec > 0 -> label[0] else label[1].
      const auto r0 = std::lower_bound(cls.begin(), cls.end(), m.labels[0]) - cls.begin();
      out[i] = dv(r0, i) > 0 ? m.labels[0] : m.labels[1];
    } else {
      // argmax in liblinear's label order (first maximum wins, as in predict_values()).
      int best = 0;
      double best_v = -std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < m.labels.size(); ++j) {
        const auto r = std::lower_bound(cls.begin(), cls.end(), m.labels[j]) - cls.begin();
        if (dv(r, i) > best_v) {
          best_v = dv(r, i);
          best = m.labels[j];
        }
      }
      out[i] = best;
    }
  }
  return out;
}

}  // namespace kdes::learning
