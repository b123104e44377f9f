// kdes_train: train and evaluate classifiers on a feature store with the papers'
// protocols, write reports, and save a trained recogniser.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

#include "app_common.h"
#include "kdes/eval/evaluation.h"
#include "kdes/eval/trial_merge.h"
#include "kdes/eval/training.h"
#include "kdes/io/atomic_file.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/recognizer.h"

namespace fs = std::filesystem;
using namespace kdes;

namespace {
// The summary table on stdout, then the metrics JSON and the report when asked for.
void writeResults(const eval::EvaluationReport& rep, const std::string& json_file, const std::string& report_dir) {
  std::cout << eval::summaryTable(rep);
  if (!json_file.empty()) {
    io::writeFileAtomically(json_file, eval::toJson(rep).dump(2) + "\n");
    std::cout << "metrics: " << json_file << "\n";
  }
  if (!report_dir.empty()) {
    const auto files = eval::writeReport(rep, report_dir);
    std::cout << "report: " << files.front() << " (" << files.size() - 1 << " plots)\n";
  }
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Train and evaluate recognisers on a feature store made by kdes_extract"};
  app::setupApp(app);
  app.footer(
      "Examples:\n"
      "  kdes_train out/features --protocol instance-lso --combine --report out/report\n"
      "  kdes_train out/features --protocol category --trials 10 --json metrics.json\n"
      "  kdes_train out/features --protocol category --trials 10 --only-trial 3 --json t3.json  # one split\n"
      "  kdes_train --merge-trials t*.json --json metrics.json --report out/report  # = the full run\n"
      "  kdes_train out/features --label category --save-model model.h5   # train on every frame\n"
      "  kdes_train out/features --protocol instance-lso --descriptors depth --combine --block-weights auto\n"
      "  kdes_train out/features --descriptors depth --block-weights spin=2,depth-lbp=0.5 --save-model m.h5\n"
      "Protocols: instance-lso, instance-acf, category, category-subsampled, greedy.\n"
      "Exit codes: 0 ok, 1 usage, 2 input error.");
  std::string dir, protocol, label, descriptors, report_dir, json_file, model_file, block_norm = "l2", block_weights, weight_grid;
  std::string linear_svm = learning::linearImplementationName(pipeline::ClassifierParams().linear.implementation);
  std::string combination = "concatenation";
  int trials = 10, threads = 0, max_categories = 0;
  std::uint64_t seed = 1;
  bool combine = false, train_cv = false;
  std::vector<std::string> merge_trials;
  int only_trial = 0;
  app.add_option("FEATURES_DIR", dir, "output folder of kdes_extract (or its features.h5); required but with --merge-trials");
  app.add_option("--protocol", protocol, "evaluation protocol (none: train on every frame and save the model)")
      ->check(CLI::IsMember({"instance-lso", "instance-acf", "category", "category-subsampled", "greedy"}));
  app.add_option("--label", label, "what to predict without a protocol, or greedy's base (default category)")
      ->check(CLI::IsMember({"category", "instance"}));
  app.add_option("--descriptors", descriptors, "subset of the store's descriptors (comma-separated)");
  app.add_flag("--combine", combine, "also (or, for a model, only) the concatenation of the chosen descriptors");
  app.add_option("--trials,--runs", trials, "splits of instance-acf / category / category-subsampled")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--max-categories", max_categories, "category-subsampled: largest number of categories (0 = all)");
  app.add_option("--seed", seed, "seed of the random splits and of the SVMs")->capture_default_str();
  app.add_option("--report", report_dir, "write report.md and PNG plots here");
  app.add_option("--json", json_file, "write the metrics JSON here");
  app.add_option("--save-model", model_file, "train on every frame and save the recogniser here");
  app.add_option("--combination", combination,
                 "several descriptors: concatenation (one SVM on the blocks) or late-fusion (one classifier per "
                 "descriptor, weights chosen on the training frames; --block-weights implies concatenation)")
      ->check(CLI::IsMember({"late-fusion", "concatenation"}))
      ->capture_default_str();
  app.add_option("--block-normalization", block_norm, "l2: scale each descriptor block to unit norm; none: plain")
      ->check(CLI::IsMember({"l2", "none"}))->capture_default_str();
  app.add_option("--block-weights", block_weights,
                 "combined descriptors: NAME=W,... multiplies each block after the block normalisation "
                 "(unlisted blocks 1), or auto: chosen by cross-validation on the training frames (folds by video)");
  app.add_option("--block-weight-grid", weight_grid, "with --block-weights auto: the candidate weights (default 0.5,1,2)");
  app.add_flag("--train-cv", train_cv,
               "also score each method by cross-validation on the training frames only (one video held out at a time)");
  app.add_option("--threads", threads, "threads (0 = all cores)");
  app.add_option("--only-trial", only_trial,
                 "with --protocol: evaluate only split I of the protocol (1-based; e.g. one Slurm array task "
                 "each); merge the --json files with --merge-trials")
      ->check(CLI::PositiveNumber);
  app.add_option("--merge-trials", merge_trials,
                 "merge the --json files of --only-trial runs into the metrics (--json) and report (--report) "
                 "one run over every split writes");
  app.add_option("--linear-svm", linear_svm,
                 "who solves the linear SVM (-s 1 -c 10): in-place (kdes, on the float features, liblinear's path), in-place-parallel (classes in parallel, own seeded orders) or liblinear")
      ->check(CLI::IsMember({"in-place", "in-place-parallel", "liblinear"}))
      ->capture_default_str();
  if (int rc = app::parse(app, argc, argv); rc >= 0) return rc;
  auto err = [](const std::string& m) { std::cerr << "kdes_train: " << m << "\n"; };
  if (threads > 0) omp_set_num_threads(threads);
  if (!merge_trials.empty()) {  // no store needed: the trial files hold every number
    if (only_trial) {
      err("--merge-trials and --only-trial exclude each other");
      return app::kUsage;
    }
    try {
      const eval::EvaluationReport rep = eval::mergeTrialFiles(merge_trials);
      writeResults(rep, json_file, report_dir);
    } catch (const std::exception& e) {
      err(e.what());
      return app::kInputError;
    }
    return app::kOk;
  }
  if (dir.empty()) {
    err("FEATURES_DIR is required (or --merge-trials FILE...)");
    return app::kUsage;
  }
  if (only_trial && (protocol.empty() || protocol == "greedy")) {
    err("--only-trial needs a --protocol other than greedy (greedy needs every split at once)");
    return app::kUsage;
  }

  const fs::path base = fs::is_directory(dir) ? fs::path(dir) : fs::path(dir).parent_path();
  const fs::path store_path = fs::is_directory(dir) ? base / "features.h5" : fs::path(dir);
  // The store is opened (archive, frames, failures, config checked) before the flags are
  // checked against it; only the chosen descriptors' matrices are then read.
  std::optional<pipeline::FeatureStoreReader> reader;
  try {
    if (!fs::exists(store_path)) {
      err(store_path.string() + ": no feature store (run kdes_extract first; an unfinished sharded run has none yet)");
      return app::kInputError;
    }
    reader.emplace(store_path.string());
  } catch (const std::exception& e) {
    err(e.what());
    return app::kInputError;
  }
  std::vector<std::string> chosen;
  try {
    if (!descriptors.empty())
      for (auto t : pipeline::parseDescriptorList(descriptors)) chosen.push_back(pipeline::descriptorName(t));
  } catch (const std::exception& e) {
    err(e.what());
    return app::kUsage;
  }
  const std::vector<std::string>& stored = reader->descriptors();
  for (const auto& d : chosen)
    if (std::find(stored.begin(), stored.end(), d) == stored.end()) {
      err(store_path.string() + " has no " + d + " features (extracted: " +
          reader->metadata().config.value("descriptors", "?") + ")");
      return app::kInputError;
    }
  if (chosen.empty()) chosen = stored;
  try {  // canonical order (depth descriptors first), as in the papers' tables
    chosen = pipeline::canonicalDescriptorNames(chosen);
  } catch (const std::exception& e) {
    // Only the store's own names can fail here (the flag's were parsed above).
    err(store_path.string() + ": its features are not all descriptors this kdes knows (" + e.what() + ")");
    return app::kInputError;
  }
  pipeline::FeatureStore store;
  try {
    store = reader->load(chosen);  // every run below (protocols, greedy, --combine, the model) uses only these
    reader.reset();                // closes the file
  } catch (const std::exception& e) {
    err(e.what());
    return app::kInputError;
  }

  pipeline::ClassifierParams cp;
  cp.block_normalization = block_norm;
  cp.combination = combination;
  if (block_weights == "auto") {
    cp.auto_block_weights = true;
    if (!weight_grid.empty()) {
      try {
        cp.block_weight_grid = pipeline::parseBlockWeightGrid(weight_grid);
      } catch (const std::exception& e) {
        err(std::string("--block-weight-grid: ") + e.what());
        return app::kUsage;
      }
    }
  } else if (!block_weights.empty()) {
    try {
      cp.block_weights = pipeline::parseBlockWeights(block_weights, chosen);
    } catch (const std::exception& e) {
      err(std::string("--block-weights: ") + e.what());
      return app::kUsage;
    }
  }
  cp.seed = seed;
  cp.threads = threads;
  cp.linear.rand_seed = static_cast<unsigned>(seed);
  cp.linear.implementation = learning::parseLinearImplementation(linear_svm);
  try {
    if (!store.config.contains("config")) throw std::runtime_error(store_path.string() + ": the store records no configuration");
    cp.power = pipeline::configFromJson(store.config.at("config")).power;
  } catch (const std::exception& e) {
    err(e.what());
    return app::kInputError;
  }

  if (!protocol.empty()) {
    eval::EvaluationOptions eo;
    eo.protocol = protocol;
    eo.label = eval::parseLabelKind(label.empty() ? "category" : label);
    eo.splits.trials = trials;
    eo.splits.seed = seed;
    eo.splits.max_categories = max_categories;
    eo.descriptors = chosen;
    eo.combine = combine;
    eo.classifier = cp;
    eo.train_cv = train_cv;
    eo.only_split = only_trial;
    eo.log = [](const std::string& m) { std::cerr << m << "\n"; };
    try {
      // Without a model to train afterwards the store's features may be consumed: the
      // combination then trains on one design matrix built in their place (half the memory).
      const eval::EvaluationReport rep = model_file.empty() ? eval::evaluate(std::move(store), eo) : eval::evaluate(store, eo);
      writeResults(rep, json_file, report_dir);
    } catch (const std::invalid_argument& e) {
      err(e.what());
      return app::kInputError;
    } catch (const std::exception& e) {
      err(e.what());
      return app::kInputError;
    }
  }

  if (protocol.empty() && model_file.empty()) model_file = (base / "model.h5").string();
  if (!model_file.empty()) {
    try {
      const std::string lab = label.empty() ? (protocol.empty() ? "category" : eval::labelKindName(eval::protocolLabel(
                                                                                  protocol == "greedy" ? eval::Protocol::Category : eval::parseProtocol(protocol))))
                                            : label;
      if (chosen.size() > 1 && !combine)
        std::cerr << "kdes_train: several descriptors chosen; the saved model combines them (" << chosen.size() << " blocks)\n";
      eval::TrainOptions to;
      to.label = eval::parseLabelKind(lab);
      to.descriptors = chosen;
      to.classifier = cp;
      to.record = {{"features", fs::absolute(store_path).string()}, {"kdes_version", app::versionString()}};
      if (!protocol.empty()) to.record["evaluated_with"] = protocol;
      to.log = [](const std::string& m) { std::cerr << "kdes_train: " << m << "\n"; };
      const pipeline::Recognizer rec = eval::trainRecognizer(store, (base / "codebooks.h5").string(), to);
      rec.save(model_file);
      std::cout << "model: " << model_file << " (" << lab << " recognition, " << rec.classifier().classes().size()
                << " classes, " << store.size() << " training frames)\n";
    } catch (const std::exception& e) {
      err(e.what());
      return app::kInputError;
    }
  }
  return app::kOk;
}
