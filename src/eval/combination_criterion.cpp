#include "kdes/eval/combination_criterion.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace kdes::eval {
namespace {

pipeline::FeatureSet columnsOf(const pipeline::FeatureStore& s, const std::vector<std::string>& names,
                               const std::vector<int>& idx) {
  pipeline::FeatureSet out;
  for (const auto& n : names) {
    const auto it = s.features.find(n);
    if (it == s.features.end()) throw std::invalid_argument("the feature store has no descriptor \"" + n + "\"");
    Eigen::MatrixXf c(it->second.rows(), static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) c.col(static_cast<Eigen::Index>(k)) = it->second.col(idx[k]);
    out[n] = std::move(c);
  }
  return out;
}

std::string pct(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 100 * v);
  return b;
}

}  // namespace

std::vector<CombinationCandidate> combinationCandidates(const pipeline::ClassifierParams& base) {
  pipeline::ClassifierParams p = base;
  p.block_weights.clear();
  p.auto_block_weights = false;
  p.combination = "concatenation";
  std::vector<CombinationCandidate> c;
  c.push_back({"(1) concatenation, equal l2 blocks", p});
  pipeline::ClassifierParams lf = p;
  lf.combination = "late-fusion";
  lf.fusion_weight_grid = {1};
  c.push_back({"(2) late fusion, equal weights", lf});
  pipeline::ClassifierParams bw = p;
  bw.auto_block_weights = true;
  c.push_back({"(3) concatenation, block weights by cv", bw});
  pipeline::ClassifierParams lw = p;
  lw.combination = "late-fusion";
  lw.fusion_weight_grid = {0, 0.5, 1, 2};  // the rule's grid, whatever the base's
  c.push_back({"(4) late fusion, weights by cv", lw});
  return c;
}

double outOfFoldAccuracy(const pipeline::FeatureStore& store, const std::vector<int>& train,
                         const std::vector<std::string>& descriptors, LabelKind label,
                         const pipeline::ClassifierParams& params, int folds) {
  std::vector<frames::FrameId> ids;
  ids.reserve(train.size());
  for (int i : train) ids.push_back(store.frames.at(static_cast<std::size_t>(i)));
  const std::vector<int> groups = validationGroups(ids, label, folds);
  const std::set<int> values(groups.begin(), groups.end());
  long correct = 0, total = 0;
  for (int g : values) {
    std::vector<int> tr, va;
    std::vector<frames::FrameId> tr_ids;
    std::vector<std::string> ytr, yva;
    for (std::size_t k = 0; k < train.size(); ++k)
      if (groups[k] == g) {
        va.push_back(train[k]);
        yva.push_back(labelOf(ids[k], label));
      } else {
        tr.push_back(train[k]);
        tr_ids.push_back(ids[k]);
        ytr.push_back(labelOf(ids[k], label));
      }
    if (va.empty() || std::set<std::string>(ytr.begin(), ytr.end()).size() < 2) continue;
    // Nested: the candidate's own choices see the other folds only, cut the same way.
    pipeline::ObjectClassifier clf(params);
    clf.fitColumns(store.features, tr, descriptors, ytr, validationGroups(tr_ids, label, folds));
    const auto pred = clf.predict(columnsOf(store, descriptors, va));
    for (std::size_t k = 0; k < pred.size(); ++k) correct += pred[k] == yva[k];
    total += static_cast<long>(va.size());
  }
  return total > 0 ? static_cast<double>(correct) / static_cast<double>(total) : std::numeric_limits<double>::quiet_NaN();
}

std::size_t chooseByRule(const std::vector<double>& means, double margin) {
  std::size_t best = 0;
  while (best < means.size() && !std::isfinite(means[best])) ++best;
  if (best == means.size()) return 0;
  for (std::size_t i = best + 1; i < means.size(); ++i)
    if (std::isfinite(means[i]) && means[i] > means[best] + margin) best = i;
  return best;
}

CriterionResult combinationCriterion(const pipeline::FeatureStore& store, const std::vector<std::string>& descriptors,
                                     const std::vector<Split>& splits, LabelKind label,
                                     const std::vector<CombinationCandidate>& candidates,
                                     const CriterionOptions& options) {
  if (descriptors.size() < 2) throw std::invalid_argument("the combination criterion needs at least two descriptors");
  if (candidates.empty()) throw std::invalid_argument("the combination criterion needs a candidate");
  if (splits.empty()) throw std::invalid_argument("the combination criterion needs a split");
  CriterionResult r;
  for (const auto& s : splits) r.splits.push_back(s.name);
  r.accuracy.assign(candidates.size(), {});
  for (const auto& s : splits)
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const double a = outOfFoldAccuracy(store, s.train, descriptors, label, candidates[c].params, options.folds);
      r.accuracy[c].push_back(a);
      if (options.log) options.log("  criterion, " + s.name + ", " + candidates[c].name + ": " + pct(a) + " %");
    }
  std::vector<double> means;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    r.candidates.push_back(candidates[c].name);
    r.summary.push_back(meanSd(r.accuracy[c]));
    means.push_back(r.summary.back().mean);
  }
  r.winner = chooseByRule(means, options.margin);
  return r;
}

std::string criterionTable(const CriterionResult& r, double margin) {
  std::ostringstream os;
  os << "training-only criterion: out-of-fold accuracy % on each split's training frames (nested)\n";
  std::size_t w = 12;
  for (const auto& n : r.candidates) w = std::max(w, n.size());
  for (std::size_t c = 0; c < r.candidates.size(); ++c) {
    std::string per;
    for (double a : r.accuracy[c]) per += (per.empty() ? "" : " / ") + pct(a);
    char buf[512];
    std::snprintf(buf, sizeof buf, "  %-*s  %s%s  (%s)%s\n", static_cast<int>(w), r.candidates[c].c_str(),
                  pct(r.summary[c].mean).c_str(),
                  r.summary[c].n > 1 ? (" +- " + pct(r.summary[c].sd)).c_str() : "", per.c_str(),
                  c == r.winner ? "  <- chosen" : "");
    os << buf;
  }
  os << "rule: a more complex candidate replaces the current choice only when it is more than " << pct(margin)
     << " points above it\n";
  return os.str();
}

}  // namespace kdes::eval
