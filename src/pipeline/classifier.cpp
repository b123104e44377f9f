#include "kdes/pipeline/classifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "kdes/core/sampling.h"
#include "kdes/frames/dataset.h"
#include "kdes/io/json_fields.h"
#include "kdes/learning/serialization.h"
#include "kdes/pooling/emk.h"

namespace kdes::pipeline {

namespace {

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

void checkWeight(const std::string& what, double w) {
  if (!std::isfinite(w) || w <= 0)
    throw std::invalid_argument("block weight " + what + " must be a finite number > 0, got " + number(w));
}

// Validation folds over n frames: one per distinct value of `groups` (when it labels every
// frame and has two values at least), else a split into `k` folds by a permutation drawn
// from `seed`; each fold's frames sorted. `how` says which ("3 folds by group<suffix>").
std::vector<std::vector<int>> validationFolds(const std::vector<int>& groups, int n, std::uint64_t seed, int k,
                                              const std::string& suffix, std::string& how) {
  std::vector<std::vector<int>> val;
  const std::set<int> distinct(groups.begin(), groups.end());
  if (groups.size() == static_cast<std::size_t>(n) && distinct.size() >= 2) {
    for (int g : distinct) {
      val.emplace_back();
      for (int i = 0; i < n; ++i)
        if (groups[i] == g) val.back().push_back(i);
    }
    how = std::to_string(distinct.size()) + " folds by group" + suffix;
    return val;
  }
  std::vector<int> perm(n);
  for (int i = 0; i < n; ++i) perm[i] = i;
  core::SeededRng rng(seed);
  for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[static_cast<int>(rng.below(static_cast<std::uint64_t>(i) + 1))]);
  val.assign(static_cast<std::size_t>(k), {});
  for (int i = 0; i < n; ++i) val[static_cast<std::size_t>(i % k)].push_back(perm[i]);
  for (auto& v : val) std::sort(v.begin(), v.end());
  how = "a seeded " + std::to_string(k) + "-fold split";
  return val;
}

FeatureSet pick(const FeatureSet& X, const std::vector<std::string>& names, const std::vector<int>& idx) {
  FeatureSet out;
  for (const auto& n : names) {
    const Eigen::MatrixXf& m = X.at(n);
    Eigen::MatrixXf c(m.rows(), static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) c.col(static_cast<Eigen::Index>(k)) = m.col(idx[k]);
    out[n] = std::move(c);
  }
  return out;
}

}  // namespace

std::map<std::string, double> parseBlockWeights(const std::string& text, const std::vector<std::string>& allowed) {
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  std::map<std::string, double> out;
  std::stringstream ss(text);
  std::string item;
  bool any = false;
  while (std::getline(ss, item, ',')) {
    any = true;
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("block weights: \"" + trim(item) + "\" is not NAME=WEIGHT (e.g. spin=2)");
    const std::string name = trim(item.substr(0, eq)), value = trim(item.substr(eq + 1));
    if (name.empty()) throw std::invalid_argument("block weights: \"" + trim(item) + "\" has no descriptor name");
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw std::invalid_argument("block weights: \"" + name + "\" is not one of the descriptors used (" + list + ")");
    }
    double w = 0;
    std::size_t used = 0;
    try {
      w = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (value.empty() || used != value.size())
      throw std::invalid_argument("block weights: the weight of " + name + " (\"" + value + "\") is not a number");
    checkWeight("of " + name, w);
    if (!out.emplace(name, w).second) throw std::invalid_argument("block weights: " + name + " is given twice");
  }
  if (!any || out.empty()) throw std::invalid_argument("block weights: empty list (expected e.g. spin=2,depth-lbp=0.5 or auto)");
  return out;
}

namespace {

// Splits "a,b,c" into numbers: each item wholly a finite number at least `min` (or above
// it when `min_allowed` is false); the message names the bad item.
std::vector<double> parseNumberList(const std::string& text, double min, bool min_allowed) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v) || v < min || (!min_allowed && v == min))
      throw std::invalid_argument("\"" + item + "\" is not a number " + (min_allowed ? ">= " : "> ") + number(min));
    out.push_back(v);
  }
  return out;
}

}  // namespace

std::vector<double> parseBlockWeightGrid(const std::string& text) {
  const std::vector<double> grid = parseNumberList(text, 0, false);
  if (grid.empty()) throw std::invalid_argument("empty list");
  return grid;
}

std::vector<double> parseFusionWeightGrid(const std::string& text) {
  const std::vector<double> grid = parseNumberList(text, 0, true);
  if (std::none_of(grid.begin(), grid.end(), [](double v) { return v > 0; }))
    throw std::invalid_argument("needs a value > 0");
  return grid;
}

std::string formatBlockWeights(const std::map<std::string, double>& weights) {
  std::string s;
  for (const auto& [n, w] : weights) s += (s.empty() ? "" : ",") + n + "=" + number(w);
  return s;
}

ObjectClassifier::ObjectClassifier(ClassifierParams params) : params_(std::move(params)) {
  if (params_.block_normalization != "l2" && params_.block_normalization != "none")
    throw std::invalid_argument("block normalization must be \"l2\" or \"none\", got \"" + params_.block_normalization + "\"");
  for (const auto& [n, w] : params_.block_weights) checkWeight("of " + n, w);
  if (params_.auto_block_weights) {
    if (params_.block_weight_grid.empty()) throw std::invalid_argument("block weights: the automatic choice needs a grid");
    for (double w : params_.block_weight_grid) checkWeight("grid value", w);
    if (params_.block_weight_passes < 1) throw std::invalid_argument("block weights: at least one pass");
  }
  if (params_.combination != "late-fusion" && params_.combination != "concatenation")
    throw std::invalid_argument("combination must be \"late-fusion\" or \"concatenation\", got \"" + params_.combination + "\"");
  bool positive = false;
  for (double w : params_.fusion_weight_grid) {
    if (!std::isfinite(w) || w < 0) throw std::invalid_argument("late-fusion weight grid: " + number(w) + " is not a finite number >= 0");
    positive = positive || w > 0;
  }
  if (!positive) throw std::invalid_argument("late-fusion weight grid: needs a value > 0");
}

Eigen::MatrixXf ObjectClassifier::design(const FeatureSet& X, const std::vector<int>* columns) const {
  long n = -1, rows = 0;
  for (const auto& d : descriptors_) {
    const auto it = X.find(d);
    if (it == X.end()) throw std::invalid_argument("classifier: features of descriptor " + d + " are missing");
    if (n >= 0 && it->second.cols() != n) throw std::invalid_argument("classifier: descriptor blocks differ in frame count");
    n = it->second.cols();
    rows += it->second.rows();
  }
  if (columns)
    for (const int j : *columns)
      if (j < 0 || j >= n)
        throw std::invalid_argument("classifier: frame " + std::to_string(j) + " is outside the " + std::to_string(n) +
                                    " frames of the features");
  const Eigen::Index m = columns ? static_cast<Eigen::Index>(columns->size()) : n;
  // Built block by block straight into the one output matrix (no transformed copy of a
  // whole block): the memory is the input plus the design matrix.
  Eigen::MatrixXf D(rows, m);
  long r = 0;
  for (const auto& d : descriptors_) {
    const Eigen::MatrixXf& B = X.at(d);
    blockDesign(B, d, columns, D.middleRows(r, B.rows()));
    r += B.rows();
  }
  return D;
}

void ObjectClassifier::blockDesign(const Eigen::MatrixXf& B, const std::string& d, const std::vector<int>* columns,
                                   Eigen::Ref<Eigen::MatrixXf> out) const {
  const bool several = descriptors_.size() > 1;
  const bool normalize = several && params_.block_normalization == "l2";
  const bool cov = d == "covariance";
  float weight = 1.f;
  if (several) {
    const auto w = weights_.find(d);
    if (w != weights_.end() && w->second != 1.0) weight = static_cast<float>(w->second);
  }
  const Eigen::Index m = columns ? static_cast<Eigen::Index>(columns->size()) : B.cols();
  Eigen::MatrixXf t(B.rows(), 1);
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Index j = columns ? (*columns)[static_cast<std::size_t>(k)] : k;
    t = B.col(j);
    if (cov) t = scalers_.at(d).transform(t);
    else pooling::powerTransformInPlace(t, params_.power);
    if (normalize) {
      const float norm = t.norm();
      if (norm > 0) t /= norm;
    }
    if (weight != 1.f) t *= weight;
    out.col(k) = t;
  }
}

void ObjectClassifier::fit(const FeatureSet& X, const std::vector<std::string>& descriptors,
                           const std::vector<std::string>& labels, const std::vector<int>& groups) {
  fitFrames(X, nullptr, descriptors, labels, groups);
}

void ObjectClassifier::fitColumns(const FeatureSet& X, const std::vector<int>& columns,
                                  const std::vector<std::string>& descriptors, const std::vector<std::string>& labels,
                                  const std::vector<int>& groups) {
  if (columns.size() != labels.size())
    throw std::invalid_argument("classifier: " + std::to_string(columns.size()) + " frames but " +
                                std::to_string(labels.size()) + " labels");
  fitFrames(X, &columns, descriptors, labels, groups);
}

void ObjectClassifier::fitFrames(const FeatureSet& X, const std::vector<int>* columns,
                                 const std::vector<std::string>& descriptors, const std::vector<std::string>& labels,
                                 const std::vector<int>& groups) {
  if (descriptors.empty()) throw std::invalid_argument("classifier: no descriptors");
  if (!groups.empty() && groups.size() != labels.size())
    throw std::invalid_argument("classifier: " + std::to_string(groups.size()) + " groups for " +
                                std::to_string(labels.size()) + " labels");
  for (const auto& d : descriptors)
    if (!X.count(d)) throw std::invalid_argument("classifier: features of descriptor " + d + " are missing");
  useDescriptors(descriptors);
  // Given or automatic block weights are weights of the concatenation: they imply it.
  if (descriptors_.size() > 1 && params_.combination == "late-fusion" && !params_.auto_block_weights &&
      params_.block_weights.empty()) {
    if (columns)
      fitLateFusion(pick(X, descriptors_, *columns), labels, groups);
    else
      fitLateFusion(X, labels, groups);
    return;
  }
  if (params_.auto_block_weights && descriptors_.size() > 1) weights_ = chooseWeights(X, columns, labels, groups);
  fitWithWeights(X, columns, labels);
}

void ObjectClassifier::fitLateFusion(const FeatureSet& X, const std::vector<std::string>& labels,
                                     const std::vector<int>& groups) {
  classes_ = labels;
  std::sort(classes_.begin(), classes_.end(), frames::naturalLess);
  classes_.erase(std::unique(classes_.begin(), classes_.end()), classes_.end());
  if (classes_.size() < 2) throw std::invalid_argument("classifier: training needs at least two classes");
  const int n = static_cast<int>(labels.size());
  const auto k = static_cast<Eigen::Index>(classes_.size());
  const std::size_t m = descriptors_.size();
  auto classIndex = [&](const std::string& c) {
    return static_cast<Eigen::Index>(std::lower_bound(classes_.begin(), classes_.end(), c, frames::naturalLess) - classes_.begin());
  };
  std::vector<Eigen::Index> y(n);
  for (int i = 0; i < n; ++i) y[i] = classIndex(labels[i]);
  // Folds: one per group value, or a seeded 3-fold split.
  std::string how;
  const std::vector<std::vector<int>> val = validationFolds(groups, n, core::deriveSeed(params_.seed, 0x1a7e), 3, "", how);
  ClassifierParams single = params_;
  single.auto_block_weights = false;
  single.block_weights.clear();
  // Out-of-fold scores (classes x frames per descriptor); NaN: not scored (a class the
  // fold's training frames lack, or a fold that could not be trained).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::MatrixXd> oof(m, Eigen::MatrixXd::Constant(k, n, nan));
  std::vector<char> scored(n, 0);
  for (const auto& v : val) {
    std::vector<char> in_val(n, 0);
    for (int i : v) in_val[i] = 1;
    std::vector<int> tr;
    std::vector<std::string> ytr;
    for (int i = 0; i < n; ++i)
      if (!in_val[i]) {
        tr.push_back(i);
        ytr.push_back(labels[i]);
      }
    if (v.empty() || std::set<std::string>(ytr.begin(), ytr.end()).size() < 2) continue;
    for (std::size_t d = 0; d < m; ++d) {
      ObjectClassifier c(single);
      c.fit(pick(X, {descriptors_[d]}, tr), {descriptors_[d]}, ytr);
      const Eigen::MatrixXd S = c.scores(pick(X, {descriptors_[d]}, v));
      for (Eigen::Index r = 0; r < S.rows(); ++r) {
        const Eigen::Index row = classIndex(c.classes()[r]);
        for (std::size_t j = 0; j < v.size(); ++j) oof[d](row, v[j]) = S(r, static_cast<Eigen::Index>(j));
      }
    }
    for (int i : v) scored[i] = 1;
  }
  long total = 0;
  for (int i = 0; i < n; ++i) total += scored[i];
  std::vector<double> w(m, 1.0), s(m, 1.0);
  for (std::size_t d = 0; d < m; ++d) {  // s_d = 1 / sd of the finite out-of-fold scores
    double sum = 0, sq = 0;
    long c = 0;
    for (Eigen::Index i = 0; i < oof[d].size(); ++i)
      if (std::isfinite(oof[d](i))) sum += oof[d](i), sq += oof[d](i) * oof[d](i), ++c;
    const double var = c > 1 ? (sq - sum * sum / c) / (c - 1) : 0.0;
    if (var > 0) s[d] = 1.0 / std::sqrt(var);
  }
  auto correct = [&](const std::vector<double>& cand) {
    long ok = 0;
    for (int i = 0; i < n; ++i) {
      if (!scored[i]) continue;
      Eigen::Index best = -1;
      double best_v = -std::numeric_limits<double>::infinity();
      for (Eigen::Index r = 0; r < k; ++r) {
        double f = 0;
        for (std::size_t d = 0; d < m; ++d)
          if (cand[d] > 0) f += std::isfinite(oof[d](r, i)) ? cand[d] * s[d] * oof[d](r, i) : -std::numeric_limits<double>::infinity();
        if (f > best_v) best_v = f, best = r;
      }
      ok += best == y[i];
    }
    return ok;
  };
  long best = total > 0 ? correct(w) : 0;
  const long start = best;
  for (int pass = 0; total > 0 && pass < 10; ++pass) {
    bool changed = false;
    for (std::size_t d = 0; d < m; ++d)
      for (double g : params_.fusion_weight_grid) {
        if (g == w[d]) continue;
        std::vector<double> cand = w;
        cand[d] = g;
        if (std::all_of(cand.begin(), cand.end(), [](double v) { return v == 0; })) continue;
        const long c = correct(cand);
        if (c > best) best = c, w = cand, changed = true;
      }
    if (!changed) break;
  }
  weights_.clear();
  for (std::size_t d = 0; d < m; ++d) {
    weights_[descriptors_[d]] = w[d];
    scales_[descriptors_[d]] = s[d];
    if (w[d] == 0) continue;
    ObjectClassifier c(single);
    c.fit(X, {descriptors_[d]}, labels);
    for (const auto& note : c.notes()) notes_.push_back(descriptors_[d] + ": " + note);
    parts_.push_back(std::move(c));
  }
  char acc[96];
  if (total > 0)
    std::snprintf(acc, sizeof acc, "out-of-fold accuracy %.1f %% (equal weights %.1f %%)", 100.0 * best / total,
                  100.0 * start / total);
  else
    std::snprintf(acc, sizeof acc, "no usable fold: equal weights");
  notes_.push_back("late fusion of " + std::to_string(m) + " descriptors, weights chosen on the training frames (" + how +
                   "): " + formatBlockWeights(weights_) + ", " + acc);
}

std::map<std::string, double> ObjectClassifier::chooseWeights(const FeatureSet& X, const std::vector<int>* columns,
                                                              const std::vector<std::string>& labels,
                                                              const std::vector<int>& groups) {
  const int n = static_cast<int>(labels.size());
  // Folds: one per group value (validation = that group), or a seeded 2-fold split.
  std::string how;
  const std::vector<std::vector<int>> val =
      validationFolds(groups, n, core::deriveSeed(params_.seed, 0x77e1), 2, " (video)", how);
  struct Fold {
    FeatureSet Xtr, Xva;
    std::vector<std::string> ytr, yva;
  };
  std::vector<Fold> folds;
  for (const auto& v : val) {
    std::vector<char> in_val(n, 0);
    for (int i : v) in_val[i] = 1;
    std::vector<int> tr;
    for (int i = 0; i < n; ++i)
      if (!in_val[i]) tr.push_back(i);
    Fold f;
    for (int i : tr) f.ytr.push_back(labels[i]);
    for (int i : v) f.yva.push_back(labels[i]);
    if (v.empty() || std::set<std::string>(f.ytr.begin(), f.ytr.end()).size() < 2) continue;
    if (columns) {  // positions among the training frames -> columns of X
      for (int& i : tr) i = (*columns)[static_cast<std::size_t>(i)];
      std::vector<int> vc(v);
      for (int& i : vc) i = (*columns)[static_cast<std::size_t>(i)];
      f.Xtr = pick(X, descriptors_, tr);
      f.Xva = pick(X, descriptors_, vc);
    } else {
      f.Xtr = pick(X, descriptors_, tr);
      f.Xva = pick(X, descriptors_, v);
    }
    folds.push_back(std::move(f));
  }
  std::map<std::string, double> w = weights_;
  if (folds.empty()) {
    notes_.push_back("block weights: no usable validation fold in the training frames; kept " + formatBlockWeights(w));
    return w;
  }
  std::map<std::map<std::string, double>, long> cache;
  long total = 0;
  for (const auto& f : folds) total += static_cast<long>(f.yva.size());
  auto correct = [&](const std::map<std::string, double>& cand) {
    const auto it = cache.find(cand);
    if (it != cache.end()) return it->second;
    ClassifierParams p = params_;
    p.auto_block_weights = false;
    p.block_weights = cand;
    long c = 0;
    for (const auto& f : folds) {
      ObjectClassifier inner(p);
      inner.fit(f.Xtr, descriptors_, f.ytr);
      const auto pred = inner.predict(f.Xva);
      for (std::size_t i = 0; i < pred.size(); ++i) c += pred[i] == f.yva[i];
    }
    cache.emplace(cand, c);
    return c;
  };
  long best = correct(w);
  const long start = best;
  for (int pass = 0; pass < params_.block_weight_passes; ++pass) {
    bool changed = false;
    for (const auto& d : descriptors_) {
      for (double g : params_.block_weight_grid) {
        if (g == w.at(d)) continue;
        auto cand = w;
        cand[d] = g;
        const long c = correct(cand);
        if (c > best) {
          best = c;
          w = cand;
          changed = true;
        }
      }
    }
    if (!changed) break;
  }
  char acc[64];
  std::snprintf(acc, sizeof acc, "%.1f %% (start %.1f %%)", 100.0 * best / total, 100.0 * start / total);
  notes_.push_back("block weights chosen by cross-validation on the training frames (" + how + ", " +
                   std::to_string(cache.size()) + " candidates): " + formatBlockWeights(w) + ", validation accuracy " + acc);
  return w;
}

void ObjectClassifier::useDescriptors(const std::vector<std::string>& descriptors) {
  descriptors_ = descriptors;
  notes_.clear();
  classes_.clear();
  weights_.clear();
  parts_.clear();
  scales_.clear();
  for (const auto& d : descriptors_) {
    const auto w = params_.block_weights.find(d);
    weights_[d] = descriptors_.size() > 1 && w != params_.block_weights.end() ? w->second : 1.0;
  }
}

void ObjectClassifier::setClasses(const std::vector<std::string>& labels, std::vector<int>& y) {
  classes_ = labels;
  std::sort(classes_.begin(), classes_.end(), frames::naturalLess);
  classes_.erase(std::unique(classes_.begin(), classes_.end()), classes_.end());
  if (classes_.size() < 2) throw std::invalid_argument("classifier: training needs at least two classes");
  y.clear();
  for (const auto& l : labels)
    y.push_back(static_cast<int>(std::lower_bound(classes_.begin(), classes_.end(), l, frames::naturalLess) - classes_.begin()));
}

void ObjectClassifier::fitLinear(const Eigen::MatrixXf& D, const std::vector<Eigen::Index>* columns,
                                 const std::vector<int>& y) {
  learning::LinearSVMParams lp = params_.linear;
  if (lp.threads == 0) lp.threads = params_.threads;
  linear_ = learning::LinearSVM(lp);
  // The in-place implementation reads D (or its listed columns) where it is.
  const auto& rep = columns ? linear_.fit(D, *columns, y) : linear_.fit(D, y);
  for (const auto& w : rep.warnings) notes_.push_back("linear svm (" + learning::linearImplementationName(lp.implementation) + "): " + w);
}

bool ObjectClassifier::fixedDesign(const std::vector<std::string>& descriptors) const {
  if (descriptors.empty()) return false;
  for (const auto& d : descriptors)
    if (d == "covariance") return false;
  if (descriptors.size() > 1 && params_.combination == "late-fusion") return false;  // one classifier per block
  return !(params_.auto_block_weights && descriptors.size() > 1);
}

Eigen::MatrixXf ObjectClassifier::takeDesign(FeatureSet& X, const std::vector<std::string>& descriptors) {
  if (!fixedDesign(descriptors))
    throw std::logic_error("classifier: the design matrix of these descriptors depends on the training frames");
  useDescriptors(descriptors);
  long n = -1, rows = 0;
  for (const auto& d : descriptors_) {
    const auto it = X.find(d);
    if (it == X.end()) throw std::invalid_argument("classifier: features of descriptor " + d + " are missing");
    if (n >= 0 && it->second.cols() != n) throw std::invalid_argument("classifier: descriptor blocks differ in frame count");
    n = it->second.cols();
    rows += it->second.rows();
  }
  // Uninitialised: a page of D is resident only once written, and each block of X is
  // freed right after its rows are filled, so the resident total stays about X + a block.
  Eigen::MatrixXf D(rows, n);
  long r = 0;
  for (const auto& d : descriptors_) {
    const Eigen::MatrixXf B = std::move(X.at(d));  // freed at the end of this iteration
    X.at(d) = Eigen::MatrixXf();
    blockDesign(B, d, nullptr, D.middleRows(r, B.rows()));
    r += B.rows();
  }
  return D;
}

void ObjectClassifier::fitDesign(const Eigen::MatrixXf& D, const std::vector<int>& columns,
                                 const std::vector<std::string>& descriptors, const std::vector<std::string>& labels) {
  if (!fixedDesign(descriptors))
    throw std::logic_error("classifier: the design matrix of these descriptors depends on the training frames");
  if (columns.size() != labels.size())
    throw std::invalid_argument("classifier: " + std::to_string(columns.size()) + " frames but " +
                                std::to_string(labels.size()) + " labels");
  useDescriptors(descriptors);
  scalers_.clear();
  std::vector<int> y;
  setClasses(labels, y);
  const std::vector<Eigen::Index> cols(columns.begin(), columns.end());
  fitLinear(D, &cols, y);
}

void ObjectClassifier::prepareDesign(const std::vector<std::string>& descriptors) {
  if (!fixedDesign(descriptors))
    throw std::logic_error("classifier: the design matrix of these descriptors depends on the training frames");
  useDescriptors(descriptors);
  scalers_.clear();
}

void ObjectClassifier::fitBlocks(learning::SampleBlocks& blocks, const std::vector<std::string>& descriptors,
                                 const std::vector<std::string>& labels) {
  prepareDesign(descriptors);
  if (static_cast<std::size_t>(blocks.start(blocks.blocks())) != labels.size())
    throw std::invalid_argument("classifier: " + std::to_string(blocks.start(blocks.blocks())) + " frames but " +
                                std::to_string(labels.size()) + " labels");
  std::vector<int> y;
  setClasses(labels, y);
  learning::LinearSVMParams lp = params_.linear;
  if (lp.threads == 0) lp.threads = params_.threads;
  lp.implementation = learning::LinearImplementation::OutOfCore;
  linear_ = learning::LinearSVM(lp);
  const auto& rep = linear_.fitBlocks(blocks, y);
  for (const auto& w : rep.warnings) notes_.push_back("linear svm (out-of-core): " + w);
}

Eigen::MatrixXd ObjectClassifier::scoresDesign(const Eigen::MatrixXf& D, const std::vector<int>& columns) const {
  if (!isFitted()) throw std::logic_error("classifier: not trained");
  if (usesKernel()) throw std::logic_error("classifier: an RBF classifier has no fixed design matrix");
  const std::vector<Eigen::Index> cols(columns.begin(), columns.end());
  return linearScores(linear_.decisionValues(D, cols), static_cast<Eigen::Index>(cols.size()));
}

std::vector<std::string> ObjectClassifier::predictDesign(const Eigen::MatrixXf& D, const std::vector<int>& columns) const {
  const Eigen::MatrixXd S = scoresDesign(D, columns);
  std::vector<std::string> out;
  for (Eigen::Index c = 0; c < S.cols(); ++c) {
    Eigen::Index best;
    S.col(c).maxCoeff(&best);
    out.push_back(classes_[best]);
  }
  return out;
}

Eigen::MatrixXd ObjectClassifier::linearScores(const Eigen::MatrixXd& dv, Eigen::Index n) const {
  const int k = static_cast<int>(classes_.size());
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(k, n);
  const std::vector<int> cls = linear_.classes();
  for (std::size_t i = 0; i < cls.size(); ++i) S.row(cls[i]) = dv.row(static_cast<Eigen::Index>(i));
  return S;
}

void ObjectClassifier::fitWithWeights(const FeatureSet& X, const std::vector<int>* columns,
                                      const std::vector<std::string>& labels) {
  std::vector<int> y;
  setClasses(labels, y);
  scalers_.clear();
  for (const auto& d : descriptors_)
    if (d == "covariance") {
      learning::FeatureScalerParams sp;
      sp.mode = learning::ScalingMode::Standardize;
      learning::FeatureScaler s(sp);
      if (columns) s.fit(pick(X, {d}, *columns).at(d));  // covariance blocks are small (253 rows)
      else s.fit(X.at(d));
      scalers_.emplace(d, std::move(s));
    }
  const Eigen::MatrixXf D = design(X, columns);
  if (static_cast<std::size_t>(D.cols()) != labels.size())
    throw std::invalid_argument("classifier: " + std::to_string(D.cols()) + " frames but " + std::to_string(labels.size()) + " labels");
  grid_frames_ = 0;
  if (usesKernel()) {
    // The grid search on a stratified subsample when the training set is larger than
    // rbf_grid_frames (its cost is about quadratic in frames), else on every frame.
    const std::vector<int> sub = learning::stratifiedSubsample(y, params_.rbf_grid_frames, params_.seed);
    const bool subsampled = sub.size() < y.size();
    Eigen::MatrixXf Dsub;
    std::vector<int> ysub;
    if (subsampled) {
      Dsub.resize(D.rows(), static_cast<Eigen::Index>(sub.size()));
      for (std::size_t i = 0; i < sub.size(); ++i) {
        Dsub.col(static_cast<Eigen::Index>(i)) = D.col(sub[i]);
        ysub.push_back(y[static_cast<std::size_t>(sub[i])]);
      }
      grid_frames_ = sub.size();
    }
    const Eigen::MatrixXf& Dg = subsampled ? Dsub : D;
    const std::vector<int>& yg = subsampled ? ysub : y;
    const auto gs = learning::crossValidateGrid(Dg, yg, params_.kernel, params_.Cs, params_.gammas,
                                                std::min<int>(params_.folds, static_cast<int>(yg.size())),
                                                params_.seed, params_.threads);
    Dsub.resize(0, 0);
    learning::KernelSVMParams kp = params_.kernel;
    kp.C = gs.best_C;
    kp.gamma = gs.best_gamma;
    kernel_ = learning::KernelSVM(kp);
    const auto& rep = kernel_.fit(D, y);
    notes_.push_back("rbf svm: C = " + std::to_string(kp.C) + ", gamma = " + std::to_string(kp.gamma) +
                     " by " + std::to_string(params_.folds) + "-fold cross-validation" +
                     (subsampled ? " on a stratified subsample of " + std::to_string(sub.size()) + " of " +
                                       std::to_string(y.size()) + " frames"
                                 : std::string()) +
                     " (accuracy " + std::to_string(gs.best_accuracy) + ")");
    for (const auto& w : rep.warnings) notes_.push_back("libsvm: " + w);
  } else {
    fitLinear(D, nullptr, y);
  }
}

Eigen::MatrixXd ObjectClassifier::scores(const FeatureSet& X) const {
  if (!isFitted()) throw std::logic_error("classifier: not trained");
  if (lateFusion()) {
    Eigen::MatrixXd S;
    for (const auto& p : parts_) {
      const std::string& d = p.descriptors().front();
      const Eigen::MatrixXd Sd = p.scores(X);
      if (Sd.rows() != static_cast<Eigen::Index>(classes_.size()))
        throw std::logic_error("classifier: a late-fusion part has other classes");
      if (S.size() == 0) S = Eigen::MatrixXd::Zero(Sd.rows(), Sd.cols());
      S += (weights_.at(d) * scales_.at(d)) * Sd;
    }
    return S;
  }
  const Eigen::MatrixXf D = design(X);
  const int k = static_cast<int>(classes_.size());
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(k, D.cols());
  if (usesKernel()) {
    const std::vector<int> cls = kernel_.classes();
    const Eigen::MatrixXd dv = kernel_.decisionValues(D);  // pairs (i < j) in libsvm order
    int pair = 0;
    for (std::size_t i = 0; i < cls.size(); ++i)
      for (std::size_t j = i + 1; j < cls.size(); ++j, ++pair)
        for (Eigen::Index c = 0; c < D.cols(); ++c) S(dv(pair, c) > 0 ? cls[i] : cls[j], c) += 1.0 / std::max(1, k - 1);
  } else {
    S = linearScores(linear_.decisionValues(D), D.cols());
  }
  return S;
}

std::vector<std::string> ObjectClassifier::predict(const FeatureSet& X) const {
  const Eigen::MatrixXd S = scores(X);
  std::vector<std::string> out;
  for (Eigen::Index c = 0; c < S.cols(); ++c) {
    Eigen::Index best;
    S.col(c).maxCoeff(&best);
    out.push_back(classes_[best]);
  }
  return out;
}

void ObjectClassifier::save(io::ModelArchive& a, const std::string& g) const {
  a.putStrings(g + "/descriptors", descriptors_);
  a.putStrings(g + "/classes", classes_);
  nlohmann::json weights = nlohmann::json::object();
  for (const auto& [d, w] : weights_) weights[d] = w;
  nlohmann::json params = {{"power", params_.power},
                            {"block_normalization", params_.block_normalization},
                            {"block_weights", weights},
                            {"auto_block_weights", params_.auto_block_weights},
                            {"combination", lateFusion() ? "late-fusion" : "concatenation"},
                            {"fusion_scales", scales_}};
  // Only a subsampled grid search is recorded, so a model whose grid saw every frame is
  // written exactly as before the option existed.
  if (grid_frames_ > 0)
    params["rbf_grid"] = {{"max_frames", params_.rbf_grid_frames}, {"frames", grid_frames_}, {"seed", params_.seed}};
  a.putJson(g + "/params", params);
  if (lateFusion()) {
    for (const auto& p : parts_) p.save(a, g + "/part/" + p.descriptors().front());
    return;
  }
  for (const auto& [d, s] : scalers_) learning::saveFeatureScaler(a, g + "/scaler/" + d, s);
  if (usesKernel()) learning::saveKernelSVM(a, g + "/svm", kernel_);
  else learning::saveLinearSVM(a, g + "/svm", linear_);
}

ObjectClassifier ObjectClassifier::load(const io::ModelArchive& a, const std::string& g) {
  ClassifierParams p;
  std::map<std::string, double> scales;
  std::set<std::string> fusion_zero;  // late-fusion descriptors with weight 0
  std::size_t c_grid_frames = 0;      // RBF: frames of a subsampled grid search
  // Strict (io::JsonFields): every number kind- and range-checked, and unknown keys are
  // errors: a parameter added by a newer kdes must not be silently ignored (predicting
  // with it dropped would be a wrong answer, not an error).
  try {
    io::JsonFields f(a.getJson(g + "/params"), g + "/params");
    p.power = f.get<double>("power");
    p.block_normalization = f.get<std::string>("block_normalization");
    // Model files written before late fusion have neither key: concatenation.
    p.combination = f.has("combination") ? f.get<std::string>("combination") : "concatenation";
    if (p.combination != "late-fusion" && p.combination != "concatenation")
      throw std::invalid_argument("unknown combination \"" + p.combination + "\"");
    // Model files written before block weights have neither key: every weight is 1.
    if (f.has("block_weights")) {
      const nlohmann::json& bw = f.raw("block_weights");
      io::JsonFields w(bw, g + "/params: block_weights");
      for (auto it = bw.begin(); it != bw.end(); ++it) {
        const double v = w.get<double>(it.key());
        // Late fusion may drop a descriptor (weight 0); block weights are > 0.
        if (p.combination == "late-fusion" && v == 0) {
          fusion_zero.insert(it.key());
          continue;
        }
        checkWeight("of " + it.key(), v);
        p.block_weights[it.key()] = v;
      }
    }
    if (f.has("auto_block_weights")) p.auto_block_weights = f.get<bool>("auto_block_weights");
    if (f.has("fusion_scales")) {
      const nlohmann::json& fs = f.raw("fusion_scales");
      io::JsonFields sc(fs, g + "/params: fusion_scales");
      for (auto it = fs.begin(); it != fs.end(); ++it) scales[it.key()] = sc.get<double>(it.key());
    }
    std::size_t grid_frames = 0;
    if (f.has("rbf_grid")) {
      io::JsonFields rg(f.raw("rbf_grid"), g + "/params: rbf_grid");
      p.rbf_grid_frames = rg.get<std::size_t>("max_frames");
      grid_frames = rg.get<std::size_t>("frames");
      p.seed = rg.get<std::uint64_t>("seed");
      rg.finish();
      if (grid_frames == 0 || grid_frames > p.rbf_grid_frames)
        throw std::invalid_argument("rbf_grid: " + std::to_string(grid_frames) + " frames for at most " +
                                    std::to_string(p.rbf_grid_frames));
    }
    f.finish();
    c_grid_frames = grid_frames;
  } catch (const std::invalid_argument& e) {
    throw io::ModelFileError(io::ModelFileError::Kind::BadContent, a.source(), e.what());
  }
  ObjectClassifier c(p);
  c.grid_frames_ = c_grid_frames;
  c.descriptors_ = a.getStrings(g + "/descriptors");
  c.classes_ = a.getStrings(g + "/classes");
  for (const auto& d : c.descriptors_) {
    const auto w = p.block_weights.find(d);
    c.weights_[d] = c.descriptors_.size() > 1 && w != p.block_weights.end() ? w->second : 1.0;
    if (fusion_zero.count(d)) c.weights_[d] = 0;
  }
  if (c.descriptors_.size() > 1 && p.combination == "late-fusion") {
    for (const auto& d : c.descriptors_) {
      const auto sc = scales.find(d);
      if (sc == scales.end() || !std::isfinite(sc->second) || sc->second <= 0 || !std::isfinite(c.weights_[d]) ||
          c.weights_[d] < 0)
        throw io::ModelFileError(io::ModelFileError::Kind::BadContent, a.source(),
                                 g + ": late fusion without a valid weight and scale for " + d);
      c.scales_[d] = sc->second;
      if (c.weights_[d] == 0) continue;
      c.parts_.push_back(load(a, g + "/part/" + d));
      if (c.parts_.back().classes() != c.classes_ || c.parts_.back().descriptors() != std::vector<std::string>{d})
        throw io::ModelFileError(io::ModelFileError::Kind::BadContent, a.source(),
                                 g + "/part/" + d + ": not the classifier of " + d + " over the stored classes");
    }
    if (c.parts_.empty())
      throw io::ModelFileError(io::ModelFileError::Kind::BadContent, a.source(), g + ": late fusion with every weight 0");
    return c;
  }
  for (const auto& d : c.descriptors_)
    if (d == "covariance") c.scalers_.emplace(d, learning::loadFeatureScaler(a, g + "/scaler/" + d));
  if (c.usesKernel()) c.kernel_ = learning::loadKernelSVM(a, g + "/svm");
  else c.linear_ = learning::loadLinearSVM(a, g + "/svm");
  const int k = static_cast<int>(c.classes_.size());
  const std::vector<int> cls = c.usesKernel() ? c.kernel_.classes() : c.linear_.classes();
  if (k < 2 || static_cast<int>(cls.size()) != k || cls.back() != k - 1)
    throw io::ModelFileError(io::ModelFileError::Kind::BadContent, a.source(),
                             g + ": the SVM's classes do not match the stored class names");
  return c;
}

}  // namespace kdes::pipeline
