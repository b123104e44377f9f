#include "kdes/eval/trial_merge.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>

namespace kdes::eval {
namespace {

using nlohmann::json;

const json& field(const json& j, const char* name, const std::string& where) {
  if (!j.is_object() || !j.contains(name)) throw std::invalid_argument(where + ": no \"" + name + "\"");
  return j.at(name);
}

double number(const json& v) { return v.is_null() ? std::nan("") : v.get<double>(); }  // toJson writes NaN as null

}  // namespace

EvaluationReport reportFromJson(const json& j) {
  EvaluationReport r;
  try {
    r.protocol = field(j, "protocol", "metrics").get<std::string>();
    r.label = parseLabelKind(field(j, "label", "metrics").get<std::string>());
    r.seconds = j.value("seconds", 0.0);
    for (const auto& js : field(j, "splits", "metrics")) {
      Split s;
      s.name = field(js, "name", "splits[]").get<std::string>();
      s.seed = field(js, "seed", "splits[]").get<std::uint64_t>();
      s.num_categories = js.value("num_categories", 0);
      if (js.contains("excluded")) s.excluded = js.at("excluded").get<std::vector<std::string>>();
      r.splits.push_back(std::move(s));
    }
    if (j.contains("only_trial")) {
      const json& t = j.at("only_trial");
      r.only_split = field(t, "index", "only_trial").get<int>();
      r.split_count = field(t, "of", "only_trial").get<int>();
      if (r.splits.size() != 1) throw std::invalid_argument("only_trial: the report holds " + std::to_string(r.splits.size()) + " splits, not 1");
      r.splits[0].train = field(t, "train", "only_trial").get<std::vector<int>>();
      r.splits[0].test = field(t, "test", "only_trial").get<std::vector<int>>();
      const json& js = j.at("splits").at(0);
      if (r.splits[0].train.size() != js.value("train_frames", std::size_t(0)) ||
          r.splits[0].test.size() != js.value("test_frames", std::size_t(0)))
        throw std::invalid_argument("only_trial: its frame lists disagree with the split's frame counts");
    }
    for (const auto& jm : field(j, "results", "metrics")) {
      MethodResult m;
      m.name = field(jm, "name", "results[]").get<std::string>();
      m.descriptors = field(jm, "descriptors", m.name).get<std::vector<std::string>>();
      for (const auto& a : field(jm, "accuracy", m.name)) m.accuracy.push_back(number(a));
      m.summary = meanSd(m.accuracy);
      m.confusion.classes = field(jm, "classes", m.name).get<std::vector<std::string>>();
      const auto cm = field(jm, "confusion", m.name).get<std::vector<std::vector<int>>>();
      const auto k = static_cast<Eigen::Index>(m.confusion.classes.size());
      if (static_cast<Eigen::Index>(cm.size()) != k) throw std::invalid_argument(m.name + ": confusion is not classes x classes");
      m.confusion.counts = Eigen::MatrixXi::Zero(k, k);
      for (Eigen::Index a = 0; a < k; ++a) {
        if (static_cast<Eigen::Index>(cm[static_cast<std::size_t>(a)].size()) != k)
          throw std::invalid_argument(m.name + ": confusion is not classes x classes");
        for (Eigen::Index b = 0; b < k; ++b) m.confusion.counts(a, b) = cm[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
      }
      if (jm.contains("curve"))
        for (const auto& c : jm.at("curve")) {
          m.curve_n.push_back(field(c, "num_categories", "curve").get<int>());
          m.curve.push_back({number(field(c, "mean", "curve")), number(field(c, "sd", "curve")), 0});
        }
      if (jm.contains("notes")) m.notes = jm.at("notes").get<std::vector<std::string>>();
      if (jm.contains("block_weights"))
        for (const auto& w : jm.at("block_weights")) m.block_weights.push_back(w.get<std::map<std::string, double>>());
      if (jm.contains("train_cv")) {
        for (const auto& a : jm.at("train_cv")) m.train_cv.push_back(number(a));
        m.train_cv_summary = meanSd(m.train_cv);
      }
      r.results.push_back(std::move(m));
    }
    if (j.contains("greedy"))
      for (const auto& g : j.at("greedy")) {
        r.greedy_order.push_back(field(g, "added", "greedy").get<std::string>());
        r.greedy_accuracy.push_back({number(field(g, "mean", "greedy")), number(field(g, "sd", "greedy")), 0});
      }
    r.failed_frames = field(j, "failed_frames", "metrics").get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("malformed metrics JSON: ") + e.what());
  }
  return r;
}

EvaluationReport mergeTrialReports(const std::vector<EvaluationReport>& trials) {
  if (trials.empty()) throw std::invalid_argument("no trial reports to merge");
  const EvaluationReport& a = trials.front();
  auto describe = [](const EvaluationReport& t) { return "trial " + std::to_string(t.only_split) + "/" + std::to_string(t.split_count); };
  std::vector<const EvaluationReport*> by_index(static_cast<std::size_t>(std::max(a.split_count, 0)), nullptr);
  for (const auto& t : trials) {
    if (t.only_split == 0 || t.splits.size() != 1)
      throw std::invalid_argument("a report of " + std::to_string(t.splits.size()) +
                                  " split(s) is not a single trial (make trials with --only-trial I)");
    if (!t.greedy_order.empty()) throw std::invalid_argument("greedy reports cannot be merged");
    if (t.protocol != a.protocol || t.label != a.label)
      throw std::invalid_argument(describe(t) + " is of protocol " + t.protocol + " (" + labelKindName(t.label) +
                                  "), the first of " + a.protocol + " (" + labelKindName(a.label) + ")");
    if (t.split_count != a.split_count)
      throw std::invalid_argument(describe(t) + " comes from a run of " + std::to_string(t.split_count) +
                                  " splits, the first from one of " + std::to_string(a.split_count) +
                                  " (other --trials or data)");
    if (t.only_split < 1 || t.only_split > t.split_count) throw std::invalid_argument(describe(t) + ": no such split");
    bool same_methods = t.results.size() == a.results.size();
    for (std::size_t m = 0; same_methods && m < t.results.size(); ++m)
      same_methods = t.results[m].name == a.results[m].name && t.results[m].descriptors == a.results[m].descriptors &&
                     t.results[m].confusion.classes == a.results[m].confusion.classes;
    if (!same_methods)
      throw std::invalid_argument(describe(t) + " evaluated other descriptors or classes than the first (other --descriptors, --combine or store)");
    if (t.failed_frames != a.failed_frames)
      throw std::invalid_argument(describe(t) + " was made from a store with other failed frames (another store)");
    const EvaluationReport*& slot = by_index[static_cast<std::size_t>(t.only_split - 1)];
    if (slot) throw std::invalid_argument("trial " + std::to_string(t.only_split) + " is given twice");
    slot = &t;
  }
  std::string missing;
  for (std::size_t i = 0; i < by_index.size(); ++i)
    if (!by_index[i]) missing += (missing.empty() ? "" : ", ") + std::to_string(i + 1);
  if (!missing.empty())
    throw std::invalid_argument("trial(s) " + missing + " of " + std::to_string(a.split_count) + " are missing");

  EvaluationReport r;
  r.protocol = a.protocol;
  r.label = a.label;
  r.failed_frames = a.failed_frames;
  for (const EvaluationReport* t : by_index) {
    r.splits.push_back(t->splits[0]);
    r.seconds += t->seconds;
  }
  for (std::size_t m = 0; m < a.results.size(); ++m) {
    MethodResult out;
    out.name = a.results[m].name;
    out.descriptors = a.results[m].descriptors;
    out.confusion.classes = a.results[m].confusion.classes;
    const auto k = static_cast<Eigen::Index>(out.confusion.classes.size());
    out.confusion.counts = Eigen::MatrixXi::Zero(k, k);
    std::map<int, std::vector<double>> by_n;  // as evaluate(): the curve over the splits' category counts
    for (std::size_t i = 0; i < by_index.size(); ++i) {
      const MethodResult& tm = by_index[i]->results[m];
      out.accuracy.insert(out.accuracy.end(), tm.accuracy.begin(), tm.accuracy.end());
      out.confusion.counts += tm.confusion.counts;
      out.block_weights.insert(out.block_weights.end(), tm.block_weights.begin(), tm.block_weights.end());
      out.train_cv.insert(out.train_cv.end(), tm.train_cv.begin(), tm.train_cv.end());
      for (const auto& n : tm.notes)
        if (std::find(out.notes.begin(), out.notes.end(), n) == out.notes.end() && out.notes.size() < 20) out.notes.push_back(n);
      const int nc = r.splits[i].num_categories;
      if (nc > 0)
        for (double acc : tm.accuracy) by_n[nc].push_back(acc);
    }
    out.summary = meanSd(out.accuracy);
    if (!out.train_cv.empty()) out.train_cv_summary = meanSd(out.train_cv);
    if (by_n.size() > 1)
      for (const auto& [n, acc] : by_n) {
        out.curve_n.push_back(n);
        out.curve.push_back(meanSd(acc));
      }
    r.results.push_back(std::move(out));
  }
  return r;
}

EvaluationReport mergeTrialFiles(const std::vector<std::string>& paths) {
  std::vector<EvaluationReport> trials;
  for (const auto& p : paths) {
    std::ifstream in(p);
    if (!in) throw std::invalid_argument(p + ": cannot read the trial metrics");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
      trials.push_back(reportFromJson(j));
    } catch (const std::exception& e) {
      throw std::invalid_argument(p + ": " + e.what());
    }
    if (trials.back().only_split == 0)
      throw std::invalid_argument(p + ": not the metrics of a single trial (kdes_train --only-trial I --json FILE)");
  }
  try {
    return mergeTrialReports(trials);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--merge-trials: ") + e.what());
  }
}

}  // namespace kdes::eval
