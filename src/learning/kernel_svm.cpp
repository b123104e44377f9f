// KernelSVM over libsvm and the (C, gamma) grid search (see kernel_svm.h).
#include "kdes/learning/kernel_svm.h"

#include <libsvm/svm.h>
#include <omp.h>

#include <algorithm>
#include <stdexcept>
#include <mutex>
#include <string>

#include "kdes/core/sampling.h"
#include "library_calls.h"
#include "sparse_nodes.h"
#include "training_input.h"

namespace kdes::learning {

// libsvm's svm_model, pointing into storage owned here.
struct KernelSVM::LibsvmView {
  std::vector<svm_node> nodes;
  std::vector<svm_node*> sv;
  std::vector<std::vector<double>> coef;
  std::vector<double*> coef_rows;
  std::vector<double> rho, probA, probB;
  std::vector<int> label, nSV;
  svm_model model{};
};

namespace {

svm_parameter toLibsvm(const KernelSVMParams& p, double gamma) {
  svm_parameter s{};
  s.svm_type = C_SVC;
  s.kernel_type = static_cast<int>(p.kernel);
  s.degree = p.degree;
  s.gamma = gamma;
  s.coef0 = p.coef0;
  s.cache_size = p.cache_mb;
  s.eps = p.eps;
  s.C = p.C;
  s.nr_weight = 0;
  s.weight_label = nullptr;
  s.weight = nullptr;
  s.nu = 0.5;
  s.p = 0.1;
  s.shrinking = p.shrinking ? 1 : 0;
  s.probability = p.probability ? 1 : 0;
  return s;
}

double resolvedGamma(const KernelSVMParams& p, Eigen::Index dim) {
  return p.gamma > 0 ? p.gamma : 1.0 / static_cast<double>(dim);
}

// Trains on the given node rows; the caller holds the print capture.
KernelSVMModel trainRows(std::vector<svm_node*>& rows, std::vector<double>& y, int dim,
                         const KernelSVMParams& p) {
  svm_problem prob{};
  prob.l = static_cast<int>(rows.size());
  prob.y = y.data();
  prob.x = rows.data();
  const svm_parameter param = toLibsvm(p, resolvedGamma(p, dim));
  if (const char* err = svm_check_parameter(&prob, &param))
    throw std::invalid_argument(std::string("KernelSVM: libsvm rejects the parameters: ") + err);
  svm_model* m = svm_train(&prob, &param);
  if (!m) throw std::runtime_error("KernelSVM: libsvm svm_train() failed");
  KernelSVMModel out;
  out.kernel = p.kernel;
  out.gamma = param.gamma;
  out.degree = param.degree;
  out.coef0 = param.coef0;
  out.dim = dim;
  const int k = m->nr_class, l = m->l;
  out.support_vectors = Eigen::MatrixXd::Zero(dim, l);
  for (int i = 0; i < l; ++i)
    for (const svm_node* n = m->SV[i]; n->index != -1; ++n)
      out.support_vectors(n->index - 1, i) = n->value;
  out.sv_coef.resize(k - 1, l);
  for (int r = 0; r < k - 1; ++r)
    for (int i = 0; i < l; ++i) out.sv_coef(r, i) = m->sv_coef[r][i];
  const int pairs = k * (k - 1) / 2;
  out.rho.assign(m->rho, m->rho + pairs);
  if (m->probA && m->probB) {
    out.probA.assign(m->probA, m->probA + pairs);
    out.probB.assign(m->probB, m->probB + pairs);
  }
  out.labels.assign(m->label, m->label + k);
  out.nSV.assign(m->nSV, m->nSV + k);
  svm_free_and_destroy_model(&m);  // the SVs point into `rows`: not freed (free_sv = 0)
  return out;
}

// The sparse row of sample j of X in buf (reused across samples).
void columnNodes(const Eigen::MatrixXf& X, Eigen::Index j, std::vector<svm_node>& buf) {
  buf.clear();
  detail::appendNodes(X.col(j), -1.0, buf);
}

}  // namespace

KernelSVM::KernelSVM(KernelSVMParams params) : params_(params) {
  if (!(params_.C > 0))
    throw std::invalid_argument("KernelSVM: C must be > 0, got " + std::to_string(params_.C));
  if (params_.gamma < 0) throw std::invalid_argument("KernelSVM: gamma must be >= 0 (0 = 1/dim)");
  const int t = static_cast<int>(params_.kernel);
  if (t < 0 || t > 3)
    throw std::invalid_argument("KernelSVM: unknown kernel type " + std::to_string(t));
}

const TrainingReport& KernelSVM::fit(const Eigen::MatrixXf& X, const std::vector<int>& labels) {
  detail::checkTrainingData("KernelSVM::fit", X, labels);
  std::vector<svm_node> nodes;
  std::vector<svm_node*> rows;
  detail::denseToNodes(X, -1.0, nodes, rows);
  std::vector<double> y(labels.begin(), labels.end());
  KernelSVMModel m;
  TrainingReport report =
      detail::trainLocked(&svm_set_print_string_function, params_.verbose, params_.rand_seed,
                          [&] { m = trainRows(rows, y, static_cast<int>(X.rows()), params_); });
  setModel(std::move(m));
  report_ = std::move(report);
  return report_;
}

const KernelSVMModel& KernelSVM::model() const {
  if (!isFitted()) throw std::logic_error("KernelSVM: not fitted (call fit() or setModel())");
  return model_;
}

void KernelSVM::setModel(KernelSVMModel m) {
  const int k = static_cast<int>(m.labels.size());
  const Eigen::Index l = m.support_vectors.cols();
  const std::size_t pairs = static_cast<std::size_t>(k) * (k - 1) / 2;
  long nsv = 0;
  for (int c : m.nSV) nsv += c;
  const bool ok = k >= 2 && m.nSV.size() == static_cast<std::size_t>(k) && nsv == l &&
                  m.support_vectors.rows() == m.dim && m.sv_coef.rows() == k - 1 &&
                  m.sv_coef.cols() == l && m.rho.size() == pairs &&
                  m.probA.size() == m.probB.size() && (m.probA.empty() || m.probA.size() == pairs);
  if (!ok)
    throw std::invalid_argument("KernelSVM::setModel: inconsistent model (" + std::to_string(k) +
                                " classes, " + std::to_string(l) +
                                " support vectors of dimension " +
                                std::to_string(m.support_vectors.rows()) + ", " +
                                std::to_string(m.rho.size()) + " rho values)");
  auto v = std::make_shared<LibsvmView>();
  detail::denseToNodes(m.support_vectors, -1.0, v->nodes, v->sv);
  v->coef.resize(static_cast<std::size_t>(k - 1));
  for (int r = 0; r < k - 1; ++r) {
    v->coef[r].resize(static_cast<std::size_t>(l));
    for (Eigen::Index i = 0; i < l; ++i) v->coef[r][i] = m.sv_coef(r, i);
    v->coef_rows.push_back(v->coef[r].data());
  }
  v->rho = m.rho;
  v->probA = m.probA;
  v->probB = m.probB;
  v->label = m.labels;
  v->nSV = m.nSV;
  KernelSVMParams pp = params_;
  pp.kernel = m.kernel;
  pp.degree = m.degree;
  pp.coef0 = m.coef0;
  pp.probability = !m.probA.empty();
  v->model.param = toLibsvm(pp, m.gamma);
  v->model.nr_class = k;
  v->model.l = static_cast<int>(l);
  v->model.SV = v->sv.data();
  v->model.sv_coef = v->coef_rows.data();
  v->model.rho = v->rho.data();
  v->model.probA = v->probA.empty() ? nullptr : v->probA.data();
  v->model.probB = v->probB.empty() ? nullptr : v->probB.data();
  v->model.sv_indices = nullptr;
  v->model.label = v->label.data();
  v->model.nSV = v->nSV.data();
  v->model.free_sv = 0;
  model_ = std::move(m);
  view_ = std::move(v);
}

std::vector<int> KernelSVM::classes() const {
  return detail::distinctLabels(model().labels);
}

namespace {
void checkDim(const KernelSVMModel& m, const Eigen::MatrixXf& X) {
  if (X.rows() != m.dim)
    throw std::invalid_argument("KernelSVM: features have dimension " + std::to_string(X.rows()) +
                                ", the model " + std::to_string(m.dim));
}
}  // namespace

Eigen::MatrixXd KernelSVM::decisionValues(const Eigen::MatrixXf& X) const {
  const KernelSVMModel& m = model();
  checkDim(m, X);
  const int k = static_cast<int>(m.labels.size());
  Eigen::MatrixXd out(k * (k - 1) / 2, X.cols());
#pragma omp parallel
  {
    std::vector<svm_node> buf;
    std::vector<double> dec(out.rows());
#pragma omp for schedule(static)
    for (Eigen::Index j = 0; j < X.cols(); ++j) {
      columnNodes(X, j, buf);
      svm_predict_values(&view_->model, buf.data(), dec.data());
      for (Eigen::Index r = 0; r < out.rows(); ++r) out(r, j) = dec[r];
    }
  }
  return out;
}

std::vector<int> KernelSVM::predict(const Eigen::MatrixXf& X) const {
  const KernelSVMModel& m = model();
  checkDim(m, X);
  std::vector<int> out(static_cast<std::size_t>(X.cols()));
  const int k = static_cast<int>(m.labels.size());
#pragma omp parallel
  {
    std::vector<svm_node> buf;
    std::vector<double> dec(static_cast<std::size_t>(k * (k - 1) / 2));
#pragma omp for schedule(static)
    for (Eigen::Index j = 0; j < X.cols(); ++j) {
      columnNodes(X, j, buf);
      out[j] = static_cast<int>(svm_predict_values(&view_->model, buf.data(), dec.data()));
    }
  }
  return out;
}

Eigen::MatrixXd KernelSVM::predictProbability(const Eigen::MatrixXf& X) const {
  const KernelSVMModel& m = model();
  checkDim(m, X);
  if (m.probA.empty())
    throw std::logic_error(
        "KernelSVM::predictProbability: the model has no probability estimates (fit with "
        "probability = true)");
  const std::vector<int> cls = classes();
  const int k = static_cast<int>(cls.size());
  Eigen::MatrixXd out(k, X.cols());
#pragma omp parallel
  {
    std::vector<svm_node> buf;
    std::vector<double> prob(static_cast<std::size_t>(k));
#pragma omp for schedule(static)
    for (Eigen::Index j = 0; j < X.cols(); ++j) {
      columnNodes(X, j, buf);
      svm_predict_probability(&view_->model, buf.data(), prob.data());
      for (int c = 0; c < k; ++c) {
        const auto r = std::lower_bound(cls.begin(), cls.end(), m.labels[c]) - cls.begin();
        out(r, j) = prob[c];
      }
    }
  }
  return out;
}

std::vector<int> stratifiedFolds(const std::vector<int>& labels, int folds, std::uint64_t seed) {
  if (folds < 2)
    throw std::invalid_argument("stratifiedFolds: need at least 2 folds, got " +
                                std::to_string(folds));
  if (static_cast<std::size_t>(folds) > labels.size())
    throw std::invalid_argument("stratifiedFolds: " + std::to_string(folds) + " folds for " +
                                std::to_string(labels.size()) + " samples");
  const std::vector<int> cls = detail::distinctLabels(labels);
  std::vector<int> fold(labels.size(), 0);
  std::size_t counter = 0;
  for (std::size_t c = 0; c < cls.size(); ++c) {
    std::vector<int> idx;
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i] == cls[c]) idx.push_back(static_cast<int>(i));
    core::SeededRng rng(core::deriveSeed(seed, c));
    for (std::size_t i = idx.size(); i > 1; --i) std::swap(idx[i - 1], idx[rng.below(i)]);
    for (int i : idx)
      fold[static_cast<std::size_t>(i)] =
          static_cast<int>(counter++ % static_cast<std::size_t>(folds));
  }
  return fold;
}

std::vector<int> stratifiedSubsample(const std::vector<int>& labels, std::size_t max_samples,
                                     std::uint64_t seed) {
  const std::size_t n = labels.size();
  std::vector<int> out;
  if (max_samples == 0 || max_samples >= n) {
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<int>(i);
    return out;
  }
  const std::vector<int> cls = detail::distinctLabels(labels);
  const std::size_t k = cls.size();
  if (max_samples < k)
    throw std::invalid_argument("stratifiedSubsample: a subsample of " + std::to_string(max_samples) +
                                " cannot hold one sample of each of " + std::to_string(k) + " classes");
  std::vector<std::vector<int>> members(k);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = std::lower_bound(cls.begin(), cls.end(), labels[i]) - cls.begin();
    members[static_cast<std::size_t>(c)].push_back(static_cast<int>(i));
  }
  // Quotas: 1 each, then R = M - K shared in proportion to n_c - 1 by largest remainder.
  // R < N - K, so every quota stays below n_c (exact share < n_c - 1).
  const std::uint64_t rest = max_samples - k, pool = n - k;
  std::vector<std::size_t> quota(k, 1);
  std::vector<std::uint64_t> remainder(k, 0);
  std::uint64_t given = 0;
  for (std::size_t c = 0; c < k; ++c) {
    const std::uint64_t share = rest * (members[c].size() - 1);  // < 2^64 for any real N
    quota[c] += static_cast<std::size_t>(share / pool);
    remainder[c] = share % pool;
    given += share / pool;
  }
  std::vector<std::size_t> order(k);
  for (std::size_t c = 0; c < k; ++c) order[c] = c;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return remainder[a] > remainder[b]; });
  for (std::size_t i = 0; given < rest; ++i, ++given) ++quota[order[i]];
  constexpr std::uint64_t kSubsampleStream = 0x5ab5a3b1e;  // apart from the folds' seeds
  const std::uint64_t stream = core::deriveSeed(seed, kSubsampleStream);
  for (std::size_t c = 0; c < k; ++c) {
    std::vector<int>& idx = members[c];
    core::SeededRng rng(core::deriveSeed(stream, c));
    // Partial Fisher-Yates: the first quota[c] positions are a uniform sample.
    for (std::size_t i = 0; i < quota[c]; ++i)
      std::swap(idx[i], idx[i + static_cast<std::size_t>(rng.below(idx.size() - i))]);
    out.insert(out.end(), idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(quota[c]));
  }
  std::sort(out.begin(), out.end());
  return out;
}

GridSearchResult crossValidateGrid(const Eigen::MatrixXf& X, const std::vector<int>& labels,
                                   const KernelSVMParams& base, const std::vector<double>& Cs,
                                   const std::vector<double>& gammas, int folds, std::uint64_t seed,
                                   int num_threads) {
  detail::checkTrainingData("crossValidateGrid", X, labels);
  if (Cs.empty() || gammas.empty())
    throw std::invalid_argument("crossValidateGrid: empty C or gamma grid");
  for (double c : Cs)
    if (!(c > 0)) throw std::invalid_argument("crossValidateGrid: C values must be > 0");
  for (double g : gammas)
    if (!(g > 0)) throw std::invalid_argument("crossValidateGrid: gamma values must be > 0");
  const std::vector<int> fold = stratifiedFolds(labels, folds, seed);
  std::vector<svm_node> nodes;
  std::vector<svm_node*> rows;
  detail::denseToNodes(X, -1.0, nodes, rows);
  const int dim = static_cast<int>(X.rows());
  const long tasks = static_cast<long>(Cs.size() * gammas.size()) * folds;
  std::vector<long> correct(static_cast<std::size_t>(tasks), 0);
  std::vector<int> nonconv(static_cast<std::size_t>(tasks), 0);
  std::string error;
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();
  {
    std::lock_guard<std::mutex> lock(detail::libraryMutex());
    svm_set_print_string_function(&detail::printHook);
    // libsvm's C-SVC without probability estimates does not call rand(), so the fits are
    // independent and may run concurrently; each thread captures its own output.
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (long t = 0; t < tasks; ++t) {
      const long f = t % folds, cg = t / folds;
      KernelSVMParams p = base;
      p.C = Cs[static_cast<std::size_t>(cg / static_cast<long>(gammas.size()))];
      p.gamma = gammas[static_cast<std::size_t>(cg % static_cast<long>(gammas.size()))];
      p.probability = false;
      try {
        std::vector<svm_node*> train_rows;
        std::vector<double> y;
        for (std::size_t i = 0; i < labels.size(); ++i)
          if (fold[i] != f) {
            train_rows.push_back(rows[i]);
            y.push_back(labels[i]);
          }
        detail::OutputCapture capture(base.verbose);
        KernelSVM svm(p);
        svm.setModel(trainRows(train_rows, y, dim, p));
        TrainingReport r;
        detail::fillReport(capture.text(), r);
        nonconv[t] = r.converged ? 0 : 1;
        std::vector<Eigen::Index> held;
        for (std::size_t i = 0; i < labels.size(); ++i)
          if (fold[i] == f) held.push_back(static_cast<Eigen::Index>(i));
        Eigen::MatrixXf Xf(X.rows(), static_cast<Eigen::Index>(held.size()));
        for (std::size_t i = 0; i < held.size(); ++i)
          Xf.col(static_cast<Eigen::Index>(i)) = X.col(held[i]);
        const std::vector<int> pred = svm.predict(Xf);
        long ok = 0;
        for (std::size_t i = 0; i < held.size(); ++i)
          ok += pred[i] == labels[static_cast<std::size_t>(held[i])];
        correct[t] = ok;
      } catch (const std::exception& e) {
#pragma omp critical(kdes_cv_grid)
        if (error.empty()) error = e.what();
      }
    }
  }
  if (!error.empty()) throw std::invalid_argument("crossValidateGrid: " + error);
  GridSearchResult r;
  r.Cs = Cs;
  r.gammas = gammas;
  r.accuracy.resize(static_cast<Eigen::Index>(Cs.size()), static_cast<Eigen::Index>(gammas.size()));
  for (std::size_t ci = 0; ci < Cs.size(); ++ci)
    for (std::size_t gi = 0; gi < gammas.size(); ++gi) {
      long ok = 0;
      for (int f = 0; f < folds; ++f) {
        const std::size_t t = (ci * gammas.size() + gi) * static_cast<std::size_t>(folds) +
                              static_cast<std::size_t>(f);
        ok += correct[t];
        r.non_converged_fits += nonconv[t];
      }
      const double acc = static_cast<double>(ok) / static_cast<double>(labels.size());
      r.accuracy(static_cast<Eigen::Index>(ci), static_cast<Eigen::Index>(gi)) = acc;
      if (acc > r.best_accuracy || (ci == 0 && gi == 0)) {
        r.best_accuracy = acc;
        r.best_C = Cs[ci];
        r.best_gamma = gammas[gi];
      }
    }
  return r;
}

}  // namespace kdes::learning
