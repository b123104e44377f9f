// kdes_train: train and evaluate classifiers on a feature store with the papers'
// protocols, write reports, and save a trained recogniser.
#include <omp.h>

#include "app_common.h"
#include "kdes/eval/combination_criterion.h"
#include "kdes/eval/store_training.h"
#include "kdes/eval/trial_merge.h"

using namespace kdes;

namespace {
// The summary table on stdout, then the metrics JSON and the report when asked for.
void writeResults(const eval::EvaluationReport& rep, const std::string& json_file, const std::string& report_dir) {
  std::cout << eval::summaryTable(rep);
  if (!json_file.empty()) {
    eval::writeMetricsJson(rep, json_file);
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
  // The flags are the library call's options (eval/store_training.h), but the outputs.
  eval::StoreTrainingOptions o;
  std::string report_dir, json_file;
  std::string linear_svm = learning::linearImplementationName(o.classifier.linear.implementation);
  std::vector<std::string> merge_trials;
  bool criterion = false;
  app.add_option("FEATURES_DIR", o.features, "output folder of kdes_extract (or its features.h5); required but with --merge-trials");
  app.add_option("--protocol", o.protocol, "evaluation protocol (none: train on every frame and save the model)")
      ->check(CLI::IsMember({"instance-lso", "instance-acf", "category", "category-subsampled", "greedy"}));
  app.add_option("--label", o.label, "what to predict without a protocol, or greedy's base (default category)")
      ->check(CLI::IsMember({"category", "instance"}));
  app.add_option("--descriptors", o.descriptors, "subset of the store's descriptors (comma-separated)");
  app.add_flag("--combine", o.combine, "also (or, for a model, only) the concatenation of the chosen descriptors");
  app.add_option("--trials,--runs", o.trials, "splits of instance-acf / category / category-subsampled")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--max-categories", o.max_categories, "category-subsampled: largest number of categories (0 = all)");
  app.add_option("--seed", o.seed, "seed of the random splits and of the SVMs")->capture_default_str();
  app.add_option("--report", report_dir, "write report.md and PNG plots here");
  app.add_option("--json", json_file, "write the metrics JSON here");
  app.add_option("--save-model", o.model_path, "train on every frame and save the recogniser here");
  app.add_option("--combination", o.classifier.combination,
                 "several descriptors: concatenation (one SVM on the blocks) or late-fusion (one classifier per "
                 "descriptor, weights chosen on the training frames; --block-weights implies concatenation)")
      ->check(CLI::IsMember({"late-fusion", "concatenation"}))
      ->capture_default_str();
  app.add_option("--fusion-weight-grid", o.fusion_weight_grid,
                 "late fusion: choose each descriptor's weight from these values on the training frames "
                 "(default 0,0.5,1,2; 1: equal weights)");
  app.add_option("--block-normalization", o.classifier.block_normalization, "l2: scale each descriptor block to unit norm; none: plain")
      ->check(CLI::IsMember({"l2", "none"}))->capture_default_str();
  app.add_option("--block-weights", o.block_weights,
                 "combined descriptors: NAME=W,... multiplies each block after the block normalisation "
                 "(unlisted blocks 1), or auto: chosen by cross-validation on the training frames (folds by video)");
  app.add_option("--block-weight-grid", o.block_weight_grid, "with --block-weights auto: the candidate weights (default 0.5,1,2)");
  app.add_flag("--train-cv", o.train_cv,
               "also score each method by cross-validation on the training frames only (one video held out at a time)");
  app.add_flag("--criterion", criterion,
               "with --protocol and several descriptors: instead of testing, score the four candidate combinations "
               "by out-of-fold accuracy on each split's training frames (3 folds by instance, nested) and print "
               "the rule's choice (docs/results.md)");
  app.add_option("--threads", o.threads, "threads (0 = all cores)");
  app.add_option("--only-trial", o.only_split,
                 "with --protocol: evaluate only split I of the protocol (1-based; e.g. one Slurm array task "
                 "each); merge the --json files with --merge-trials")
      ->check(CLI::PositiveNumber);
  app.add_option("--merge-trials", merge_trials,
                 "merge the --json files of --only-trial runs into the metrics (--json) and report (--report) "
                 "one run over every split writes");
  o.memory_limit = "auto";
  app.add_option("--memory-limit", o.memory_limit,
                 "memory budget: SIZE (512M, 4G, bytes; K/M/G binary) or auto (80 % of MemAvailable); a run whose "
                 "in-memory estimate exceeds it trains and scores out of core, from the store in row blocks")
      ->capture_default_str();
  app.add_option("--linear-svm", linear_svm,
                 "who solves the linear SVM (-s 1 -c 10): in-place (kdes, on the float features, liblinear's path), in-place-parallel (classes in parallel, own seeded orders) or liblinear")
      ->check(CLI::IsMember({"in-place", "in-place-parallel", "liblinear"}))
      ->capture_default_str();
  app.add_option("--rbf-grid-frames", o.classifier.rbf_grid_frames,
                 "covariance RBF SVM: choose C and gamma by cross-validation on a seeded, class-stratified "
                 "subsample of at most this many training frames, then train once on all (0 = the grid on all)")
      ->capture_default_str();
  app.add_option("--rbf-cache-mb", o.classifier.kernel.cache_mb, "covariance RBF SVM: libsvm's kernel cache per fit (MB)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  if (int rc = app::parse(app, argc, argv); rc >= 0) return rc;
  auto err = [](const std::string& m) { std::cerr << "kdes_train: " << m << "\n"; };
  if (o.threads > 0) omp_set_num_threads(o.threads);
  if (!merge_trials.empty()) {  // no store needed: the trial files hold every number
    if (o.only_split) {
      err("--merge-trials and --only-trial exclude each other");
      return app::kUsage;
    }
    return app::exitCodeOf("kdes_train", [&] {
      writeResults(eval::mergeTrialFiles(merge_trials), json_file, report_dir);
      return app::kOk;
    });
  }
  if (o.features.empty()) {
    err("FEATURES_DIR is required (or --merge-trials FILE...)");
    return app::kUsage;
  }
  if (o.only_split && (o.protocol.empty() || o.protocol == "greedy")) {
    err("--only-trial needs a --protocol other than greedy (greedy needs every split at once)");
    return app::kUsage;
  }

  if (criterion && (o.protocol.empty() || o.protocol == "greedy")) {
    err("--criterion needs a --protocol other than greedy");
    return app::kUsage;
  }
  o.classifier.linear.implementation = learning::parseLinearImplementation(linear_svm);
  o.log = [](const std::string& m) { std::cerr << m << "\n"; };
  o.notice = err;
  return app::exitCodeOf("kdes_train", [&] {
    eval::StoreTraining run = eval::openStoreTraining(o);
    std::cerr << run.training_path << "\n";
    if (criterion) {  // the training frames of each split only; nothing is tested
      if (run.blocks_from)
        throw eval::OptionError("--criterion needs the features in memory; raise --memory-limit (" +
                                run.training_path + ")");
      std::vector<eval::Split> splits = eval::makeSplits(
          run.store.frames, eval::parseProtocol(o.protocol), {o.trials, o.seed, o.max_categories});
      if (o.only_split) {
        if (o.only_split > static_cast<int>(splits.size())) throw eval::OptionError("--only-trial: no such split");
        splits = {splits[static_cast<std::size_t>(o.only_split - 1)]};
      }
      eval::CriterionOptions co;
      co.log = o.log;
      const auto r = eval::combinationCriterion(run.store, run.descriptors, splits,
                                                eval::protocolLabel(eval::parseProtocol(o.protocol)),
                                                eval::combinationCandidates(run.classifier), co);
      std::cout << eval::criterionTable(r, co.margin);
      return app::kOk;
    }
    if (!o.protocol.empty()) writeResults(eval::evaluateStore(run), json_file, report_dir);
    if (!run.model_path.empty()) {
      const eval::TrainedModel m = eval::trainStoreModel(run);
      std::cout << "model: " << m.path << " (" << m.label << " recognition, " << m.recognizer.classifier().classes().size()
                << " classes, " << m.frames << " training frames)\n";
    }
    return app::kOk;
  });
}
