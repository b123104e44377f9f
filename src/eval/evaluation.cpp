#include "kdes/eval/evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "kdes/eval/plots.h"
#include "kdes/pipeline/store_design_blocks.h"
#include "kdes/io/atomic_file.h"
#include "kdes/frames/dataset.h"

namespace kdes::eval {
namespace fs = std::filesystem;
namespace {

pipeline::FeatureSet columns(const pipeline::FeatureStore& s, const std::vector<std::string>& names,
                             const std::vector<int>& idx) {
  pipeline::FeatureSet out;
  for (const auto& n : names) {
    const Eigen::MatrixXf& m = s.features.at(n);
    Eigen::MatrixXf c(m.rows(), static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) c.col(static_cast<Eigen::Index>(k)) = m.col(idx[k]);
    out[n] = std::move(c);
  }
  return out;
}

std::string methodName(const std::vector<std::string>& d) {
  if (d.size() == 1) return d[0];
  std::string s = "combined(";
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? "+" : "") + d[i];
  return s + ")";
}

std::string pct(double v) {
  char b[16];
  std::snprintf(b, sizeof b, "%.1f", 100 * v);
  return b;
}

std::string pctSd(const MeanSd& m) { return m.n > 1 ? pct(m.mean) + " +- " + pct(m.sd) : pct(m.mean); }

// Out of core: the store file and its rows per block (EvaluationOptions::blocks_from).
struct BlockSource {
  const pipeline::FeatureStoreReader* reader = nullptr;
  long block_rows = 0;
};

// Trains `clf` (already prepareDesign()ed or not) on the store rows `rows` out of core.
void fitFromBlocks(pipeline::ObjectClassifier& clf, const BlockSource& src, const std::vector<int>& rows,
                   const std::vector<std::string>& descs, const std::vector<std::string>& labels) {
  clf.prepareDesign(descs);
  pipeline::StoreDesignBlocks blocks(*src.reader, clf, rows, src.block_rows);
  clf.fitBlocks(blocks, descs, labels);
}

// The predictions of a trained `clf` for the store rows `rows`, scored block by block.
std::vector<std::string> predictFromBlocks(const pipeline::ObjectClassifier& clf, const BlockSource& src,
                                           const std::vector<int>& rows) {
  std::vector<std::string> out;
  if (rows.empty()) return out;
  pipeline::StoreDesignBlocks blocks(*src.reader, clf, rows, src.block_rows);
  Eigen::MatrixXf D;
  for (std::size_t b = 0; b < blocks.blocks(); ++b) {
    blocks.read(b, D);
    std::vector<int> all(static_cast<std::size_t>(D.cols()));
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
    const auto p = clf.predictDesign(D, all);
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

// Trains and tests one method on every split.
// With `design` (a takeDesign() matrix of every frame over descs), on its columns; with
// `blocks` (out of core), from the store file block by block.
MethodResult runMethod(const pipeline::FeatureStore& store, const std::vector<std::string>& descs,
                       const std::vector<Split>& splits, LabelKind label, const std::vector<std::string>& classes,
                       const pipeline::ClassifierParams& params, bool train_cv,
                       const Eigen::MatrixXf* design = nullptr, const BlockSource* blocks = nullptr) {
  MethodResult r;
  r.name = methodName(descs);
  r.descriptors = descs;
  r.confusion.classes = classes;
  r.confusion.counts = Eigen::MatrixXi::Zero(static_cast<Eigen::Index>(classes.size()), static_cast<Eigen::Index>(classes.size()));
  std::map<int, std::vector<double>> by_n;
  for (const Split& s : splits) {
    std::vector<std::string> ytr, yte;
    std::vector<int> groups;  // folds of the automatic block weights: the training frames' videos
    for (int i : s.train) {
      ytr.push_back(labelOf(store.frames[i], label));
      groups.push_back(store.frames[i].video);
    }
    for (int i : s.test) yte.push_back(labelOf(store.frames[i], label));
    // Folds of the classifier's own choices (late-fusion or automatic block weights):
    // by instance for category labels, by video for instance labels (validationGroups).
    std::vector<frames::FrameId> train_frames;
    for (int i : s.train) train_frames.push_back(store.frames[i]);
    pipeline::ObjectClassifier clf(params);
    if (blocks) fitFromBlocks(clf, *blocks, s.train, descs, ytr);
    else if (design) clf.fitDesign(*design, s.train, descs, ytr);
    else clf.fitColumns(store.features, s.train, descs, ytr, validationGroups(train_frames, label));  // no copy of the training frames
    if (descs.size() > 1) r.block_weights.push_back(clf.blockWeights());
    if (train_cv) {  // folds by video inside the training frames; the test frames are not touched
      std::vector<int> vids(groups);
      std::sort(vids.begin(), vids.end());
      vids.erase(std::unique(vids.begin(), vids.end()), vids.end());
      long correct = 0, total = 0;
      for (int v : vids) {
        std::vector<int> tr, va;
        std::vector<std::string> ytr2, yva;
        std::vector<int> g2;
        for (std::size_t k = 0; k < s.train.size(); ++k)
          if (groups[k] == v) {
            va.push_back(s.train[k]);
            yva.push_back(ytr[k]);
          } else {
            tr.push_back(s.train[k]);
            ytr2.push_back(ytr[k]);
            g2.push_back(groups[k]);
          }
        if (std::set<std::string>(ytr2.begin(), ytr2.end()).size() < 2) continue;
        pipeline::ObjectClassifier inner(params);
        if (blocks) fitFromBlocks(inner, *blocks, tr, descs, ytr2);
        else if (design) inner.fitDesign(*design, tr, descs, ytr2);
        else inner.fitColumns(store.features, tr, descs, ytr2, g2);
        const auto p = blocks   ? predictFromBlocks(inner, *blocks, va)
                       : design ? inner.predictDesign(*design, va)
                                : inner.predict(columns(store, descs, va));
        for (std::size_t k = 0; k < p.size(); ++k) correct += p[k] == yva[k];
        total += static_cast<long>(p.size());
      }
      r.train_cv.push_back(total > 0 ? static_cast<double>(correct) / total : std::nan(""));
    }
    for (const auto& n : clf.notes())
      if (std::find(r.notes.begin(), r.notes.end(), n) == r.notes.end() && r.notes.size() < 20) r.notes.push_back(n);
    const auto pred = blocks   ? predictFromBlocks(clf, *blocks, s.test)
                      : design ? clf.predictDesign(*design, s.test)
                               : clf.predict(columns(store, descs, s.test));
    const Confusion c = confusion(classes, yte, pred);
    r.confusion.counts += c.counts;
    r.accuracy.push_back(c.accuracy());
    if (s.num_categories > 0) by_n[s.num_categories].push_back(c.accuracy());
  }
  r.summary = meanSd(r.accuracy);
  if (!r.train_cv.empty()) r.train_cv_summary = meanSd(r.train_cv);
  if (by_n.size() > 1)
    for (const auto& [n, acc] : by_n) {
      r.curve_n.push_back(n);
      r.curve.push_back(meanSd(acc));
    }
  return r;
}

}  // namespace

namespace {
// `release`: the store's features, which the combination (last) may consume.
EvaluationReport evaluateStore(const pipeline::FeatureStore& store, pipeline::FeatureSet* release,
                               const EvaluationOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  auto log = opt.log ? opt.log : [](const std::string&) {};
  if (store.size() == 0) throw std::invalid_argument("the feature store holds no frames");
  BlockSource src{opt.blocks_from, opt.block_rows};
  const BlockSource* blocks = src.reader ? &src : nullptr;
  if (blocks && src.block_rows < 1) throw std::invalid_argument("out of core: a block holds at least one row");
  std::vector<std::string> stored;
  if (blocks) stored = src.reader->descriptors();
  else
    for (const auto& [name, m] : store.features) stored.push_back(name);
  std::vector<std::string> descs = opt.descriptors;
  if (descs.empty()) descs = stored;
  for (const auto& d : descs)
    if (std::find(stored.begin(), stored.end(), d) == stored.end()) {
      std::string have;
      for (const auto& name : stored) have += (have.empty() ? "" : ", ") + name;
      throw std::invalid_argument("the feature store has no descriptor \"" + d + "\" (it has: " + have + ")");
    }
  if (blocks) {
    if (src.reader->metadata().frames != store.frames)
      throw std::invalid_argument("out of core: the frames given are not the store file's");
    const pipeline::ObjectClassifier probe(opt.classifier);
    auto check = [&](const std::vector<std::string>& m) {
      if (!probe.fixedDesign(m))
        throw std::invalid_argument("out of core: " + methodName(m) +
                                    " has no fixed design matrix (a covariance block, automatic block weights or late "
                                    "fusion need the features in memory)");
    };
    if (opt.protocol != "greedy")
      for (const auto& d : descs) check({d});
    if (opt.combine && descs.size() > 1) check(descs);
    if (opt.protocol == "greedy") check(descs);
  }
  EvaluationReport rep;
  rep.protocol = opt.protocol;
  rep.failed_frames = store.failed_frames;
  const bool greedy = opt.protocol == "greedy";
  Protocol p = greedy ? (opt.label == LabelKind::Instance ? Protocol::InstanceLSO : Protocol::Category)
                      : parseProtocol(opt.protocol);
  rep.label = greedy ? opt.label : protocolLabel(p);
  rep.splits = makeSplits(store.frames, p, opt.splits);
  if (opt.only_split != 0) {
    if (greedy) throw std::invalid_argument("greedy selection needs every split at once (no single trial)");
    const int n = static_cast<int>(rep.splits.size());
    if (opt.only_split < 1 || opt.only_split > n)
      throw std::invalid_argument("trial " + std::to_string(opt.only_split) + " does not exist: protocol " +
                                  opt.protocol + " has " + std::to_string(n) + " split(s) here (1.." +
                                  std::to_string(n) + ")");
    rep.splits = {rep.splits[static_cast<std::size_t>(opt.only_split - 1)]};
    rep.only_split = opt.only_split;
    rep.split_count = n;
  }
  std::vector<std::string> classes;
  for (const auto& f : store.frames) classes.push_back(labelOf(f, rep.label));
  std::sort(classes.begin(), classes.end(), frames::naturalLess);
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  log("evaluating " + std::to_string(descs.size()) + " descriptor(s) on " + std::to_string(rep.splits.size()) +
      " split(s) of " + (greedy ? "greedy/" + protocolName(p) : opt.protocol));

  if (!greedy) {
    for (const auto& d : descs) {
      rep.results.push_back(runMethod(store, {d}, rep.splits, rep.label, classes, opt.classifier, opt.train_cv, nullptr, blocks));
      log("  " + d + ": " + pctSd(rep.results.back().summary) + " %" +
          (opt.train_cv ? " (training cv " + pctSd(rep.results.back().train_cv_summary) + " %)" : ""));
    }
    if (opt.combine && descs.size() > 1) {
      Eigen::MatrixXf design;
      pipeline::ObjectClassifier builder(opt.classifier);
      const bool one_matrix = !blocks && release && builder.fixedDesign(descs);
      if (one_matrix) {
        design = builder.takeDesign(*release, descs);
        log("  " + methodName(descs) + ": one design matrix of " + std::to_string(design.rows()) + " x " +
            std::to_string(design.cols()) + " built in place of the store's blocks");
      }
      rep.results.push_back(runMethod(store, descs, rep.splits, rep.label, classes, opt.classifier, opt.train_cv,
                                      one_matrix ? &design : nullptr, blocks));
      log("  " + rep.results.back().name + ": " + pctSd(rep.results.back().summary) + " %" +
          (opt.train_cv ? " (training cv " + pctSd(rep.results.back().train_cv_summary) + " %)" : ""));
      for (std::size_t i = 0; i < rep.results.back().block_weights.size(); ++i)
        log("    block weights, " + rep.splits[i].name + ": " + pipeline::formatBlockWeights(rep.results.back().block_weights[i]));
    }
  } else {
    std::vector<std::string> chosen, left = descs;
    while (!left.empty()) {
      MethodResult best;
      best.summary.mean = -1;
      for (const auto& d : left) {
        std::vector<std::string> trial = chosen;
        trial.push_back(d);
        MethodResult r = runMethod(store, trial, rep.splits, rep.label, classes, opt.classifier, opt.train_cv, nullptr, blocks);
        if (r.summary.mean > best.summary.mean) best = std::move(r);
      }
      const std::string added = best.descriptors.back();
      chosen.push_back(added);
      left.erase(std::find(left.begin(), left.end(), added));
      rep.greedy_order.push_back(added);
      rep.greedy_accuracy.push_back(best.summary);
      log("  greedy step " + std::to_string(chosen.size()) + ": + " + added + " -> " + pctSd(best.summary) + " %");
      rep.results.push_back(std::move(best));
    }
  }
  if (blocks) {
    rep.block_rows = src.block_rows;
    const long n = static_cast<long>(store.size());
    rep.row_blocks = static_cast<std::size_t>((n + src.block_rows - 1) / src.block_rows);
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace

EvaluationReport evaluate(const pipeline::FeatureStore& store, const EvaluationOptions& opt) {
  return evaluateStore(store, nullptr, opt);
}

EvaluationReport evaluate(pipeline::FeatureStore&& store, const EvaluationOptions& opt) {
  return evaluateStore(store, &store.features, opt);
}

nlohmann::json toJson(const EvaluationReport& r) {
  nlohmann::json j;
  j["protocol"] = r.protocol;
  j["label"] = labelKindName(r.label);
  j["seconds"] = r.seconds;
  for (const auto& s : r.splits) {
    nlohmann::json js{{"name", s.name}, {"seed", s.seed}, {"train_frames", s.train.size()}, {"test_frames", s.test.size()}};
    if (s.num_categories) js["num_categories"] = s.num_categories;
    if (!s.excluded.empty()) js["excluded"] = s.excluded;
    j["splits"].push_back(js);
  }
  for (const auto& m : r.results) {
    nlohmann::json jm{{"name", m.name}, {"descriptors", m.descriptors}, {"accuracy", m.accuracy},
                      {"mean", m.summary.mean}, {"sd", m.summary.sd}, {"classes", m.confusion.classes}};
    const auto pc = m.confusion.perClassAccuracy();
    for (std::size_t i = 0; i < pc.size(); ++i)
      jm["per_class_accuracy"][m.confusion.classes[i]] = std::isfinite(pc[i]) ? nlohmann::json(pc[i]) : nlohmann::json();
    std::vector<std::vector<int>> cm;
    for (Eigen::Index i = 0; i < m.confusion.counts.rows(); ++i) {
      cm.emplace_back();
      for (Eigen::Index k = 0; k < m.confusion.counts.cols(); ++k) cm.back().push_back(m.confusion.counts(i, k));
    }
    jm["confusion"] = cm;
    for (std::size_t i = 0; i < m.curve_n.size(); ++i)
      jm["curve"].push_back({{"num_categories", m.curve_n[i]}, {"mean", m.curve[i].mean}, {"sd", m.curve[i].sd}});
    if (!m.notes.empty()) jm["notes"] = m.notes;
    for (const auto& w : m.block_weights) jm["block_weights"].push_back(w);
    if (!m.train_cv.empty()) {
      jm["train_cv"] = m.train_cv;
      jm["train_cv_mean"] = m.train_cv_summary.mean;
      jm["train_cv_sd"] = m.train_cv_summary.sd;
    }
    j["results"].push_back(jm);
  }
  if (!r.greedy_order.empty()) {
    for (std::size_t i = 0; i < r.greedy_order.size(); ++i)
      j["greedy"].push_back({{"added", r.greedy_order[i]}, {"mean", r.greedy_accuracy[i].mean}, {"sd", r.greedy_accuracy[i].sd}});
  }
  j["failed_frames"] = r.failed_frames;
  if (r.block_rows > 0) {
    j["training"] = {{"path", "out-of-core"}, {"block_rows", r.block_rows}, {"row_blocks", r.row_blocks}};
    if (r.memory_budget > 0) j["training"]["memory_budget"] = r.memory_budget;
  }
  if (r.only_split != 0 && r.splits.size() == 1)
    j["only_trial"] = {{"index", r.only_split}, {"of", r.split_count}, {"train", r.splits[0].train},
                       {"test", r.splits[0].test}};
  return j;
}

std::string excludedSummary(const EvaluationReport& r) {
  std::vector<std::string> excluded;
  for (const auto& s : r.splits) excluded.insert(excluded.end(), s.excluded.begin(), s.excluded.end());
  if (excluded.empty()) return {};
  std::ostringstream os;
  const bool category = r.label == LabelKind::Category;
  os << "  left out: " << excluded.size();
  if (category && !r.splits.empty() && r.splits[0].num_categories > 0 && r.protocol == "category")
    os << " of " << excluded.size() + static_cast<std::size_t>(r.splits[0].num_categories) << " categories";
  else
    os << (category ? (excluded.size() == 1 ? " category" : " categories") : (excluded.size() == 1 ? " instance" : " instances"));
  os << " (the accuracy is over the others)\n";
  for (const auto& e : excluded) os << "    " << e << "\n";
  return os.str();
}

std::string summaryTable(const EvaluationReport& r) {
  std::ostringstream os;
  os << "protocol " << r.protocol << " (" << labelKindName(r.label) << " recognition, " << r.splits.size()
     << " split(s)";
  if (!r.splits.empty()) os << ", " << r.splits[0].train.size() << " train / " << r.splits[0].test.size() << " test frames";
  os << ")\n";
  os << excludedSummary(r);
  std::size_t w = 12;
  for (const auto& m : r.results) w = std::max(w, m.name.size());
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %-*s  %s\n", static_cast<int>(w), "descriptors", "accuracy %");
  os << buf;
  for (const auto& m : r.results) {
    std::snprintf(buf, sizeof buf, "  %-*s  %s", static_cast<int>(w), m.name.c_str(), pctSd(m.summary).c_str());
    os << buf;
    if (!m.train_cv.empty()) os << "   (training cv " << pctSd(m.train_cv_summary) << ")";
    os << "\n";
    if (!m.block_weights.empty())
      os << "    block weights" << (m.block_weights.size() > 1 ? " (first split)" : "") << ": "
         << pipeline::formatBlockWeights(m.block_weights.front()) << "\n";
  }
  return os.str();
}

std::vector<std::string> writeReport(const EvaluationReport& r, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": cannot create the report folder");
  std::vector<std::string> written;
  std::ostringstream md;
  const bool category = r.label == LabelKind::Category;
  md << "# kdes evaluation: " << r.protocol << "\n\n";
  md << (category ? "Category" : "Instance") << " recognition, protocol `" << r.protocol << "`, " << r.splits.size()
     << " split(s)";
  if (!r.splits.empty()) md << " (first split: " << r.splits[0].train.size() << " training and " << r.splits[0].test.size() << " test frames)";
  md << ".\n\n";
  if (const std::string left = excludedSummary(r); !left.empty()) md << "```\n" << left << "```\n\n";
  // Table laid out like the papers' (descriptor rows, accuracy column: mean +- sd over trials).
  bool any_cv = false;
  for (const auto& m : r.results) any_cv = any_cv || !m.train_cv.empty();
  md << "| descriptors | " << (category ? "category" : "instance") << " accuracy (%) | per split |"
     << (any_cv ? " training cv (%) |\n|---|---|---|---|\n" : "\n|---|---|---|\n");
  for (const auto& m : r.results) {
    std::string per;
    for (double a : m.accuracy) per += (per.empty() ? "" : ", ") + pct(a);
    if (m.accuracy.size() > 12) per = std::to_string(m.accuracy.size()) + " splits";
    md << "| " << m.name << " | " << pctSd(m.summary) << " | " << per << " |";
    if (any_cv) md << " " << (m.train_cv.empty() ? std::string("-") : pctSd(m.train_cv_summary)) << " |";
    md << "\n";
  }
  if (any_cv)
    md << "\nTraining cv: each split's training frames only, one video held out at a time (the criterion "
          "for choosing settings; the test frames take no part).\n";
  md << "\n";
  bool any_weights = false;
  for (const auto& m : r.results) any_weights = any_weights || !m.block_weights.empty();
  if (any_weights) {
    md << "Block weights of the combinations (after the block normalisation; given, or chosen by "
          "cross-validation on each split's training frames only, folds by video):\n\n"
          "| descriptors | split | block weights |\n|---|---|---|\n";
    for (const auto& m : r.results)
      for (std::size_t i = 0; i < m.block_weights.size() && i < 12; ++i)
        md << "| " << m.name << " | " << (i < r.splits.size() ? r.splits[i].name : std::to_string(i + 1)) << " | "
           << pipeline::formatBlockWeights(m.block_weights[i]) << " |\n";
    md << "\n";
  }
  if (!r.greedy_order.empty()) {
    md << "## Greedy forward selection\n\n| step | added | accuracy (%) |\n|---|---|---|\n";
    for (std::size_t i = 0; i < r.greedy_order.size(); ++i)
      md << "| " << i + 1 << " | " << r.greedy_order[i] << " | " << pctSd(r.greedy_accuracy[i]) << " |\n";
    std::vector<double> x, y, e;
    for (std::size_t i = 0; i < r.greedy_order.size(); ++i) {
      x.push_back(static_cast<double>(i + 1));
      y.push_back(100 * r.greedy_accuracy[i].mean);
      e.push_back(100 * r.greedy_accuracy[i].sd);
    }
    const std::string p = (fs::path(dir) / "greedy.png").string();
    writeLinePlotPng(p, "Greedy descriptor selection (" + r.protocol + ")", "descriptors added", "accuracy %",
                     {{"combination", x, y, e}}, 0, 100, r.greedy_order);
    written.push_back(p);
    md << "\n![greedy selection](greedy.png)\n\n";
  }
  bool any_curve = false;
  std::vector<Series> curves;
  for (const auto& m : r.results)
    if (!m.curve_n.empty()) {
      Series s{m.name, {}, {}, {}};
      for (std::size_t i = 0; i < m.curve_n.size(); ++i) {
        s.x.push_back(m.curve_n[i]);
        s.y.push_back(100 * m.curve[i].mean);
        s.err.push_back(100 * m.curve[i].sd);
      }
      curves.push_back(s);
      any_curve = true;
    }
  if (any_curve) {
    const std::string p = (fs::path(dir) / "accuracy_vs_categories.png").string();
    writeLinePlotPng(p, "Category accuracy vs number of categories", "number of categories", "accuracy %", curves, 0, 100);
    written.push_back(p);
    md << "## Accuracy against the number of categories\n\n![accuracy vs categories](accuracy_vs_categories.png)\n\n";
    md << "| n |";
    for (const auto& s : curves) md << " " << s.name << " |";
    md << "\n|---|";
    for (std::size_t i = 0; i < curves.size(); ++i) md << "---|";
    md << "\n";
    for (std::size_t i = 0; i < curves[0].x.size(); ++i) {
      md << "| " << static_cast<int>(curves[0].x[i]) << " |";
      for (const auto& s : curves) md << " " << pct(s.y[i] / 100) << " +- " << pct(s.err[i] / 100) << " |";
      md << "\n";
    }
    md << "\n";
  }
  md << "## Confusion matrices (summed over splits)\n\n";
  for (const auto& m : r.results) {
    std::string file = "confusion_" + m.name + ".png";
    for (char& c : file)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
    const std::string p = (fs::path(dir) / file).string();
    writeConfusionPng(p, m.confusion, r.protocol + ": " + m.name);
    written.push_back(p);
    md << "### " << m.name << "\n\n![confusion " << m.name << "](" << file << ")\n\n";
    md << "| class | accuracy (%) |\n|---|---|\n";
    const auto pc = m.confusion.perClassAccuracy();
    for (std::size_t i = 0; i < pc.size(); ++i)
      if (std::isfinite(pc[i])) md << "| " << m.confusion.classes[i] << " | " << pct(pc[i]) << " |\n";
    for (const auto& n : m.notes) md << "\n_" << n << "_\n";
    md << "\n";
  }
  md << "## Splits\n\n| split | seed | train | test |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.splits.size() && i < 50; ++i)
    md << "| " << r.splits[i].name << " | " << r.splits[i].seed << " | " << r.splits[i].train.size() << " | "
       << r.splits[i].test.size() << " |\n";
  for (const auto& s : r.splits)
    for (const auto& e : s.excluded) md << "\nExcluded: " << e << "\n";
  if (!r.failed_frames.empty())
    md << "\n" << r.failed_frames.size() << " frame(s) of the store could not be described and are not used.\n";
  const std::string mdp = (fs::path(dir) / "report.md").string();
  io::writeFileAtomically(mdp, md.str());
  written.insert(written.begin(), mdp);
  return written;
}

}  // namespace kdes::eval
