#include "kdes/eval/store_training.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <utility>

#include "kdes/eval/memory_budget.h"
#include "kdes/eval/training.h"
#include "kdes/io/atomic_file.h"
#include "kdes/pipeline/config.h"
#include "kdes/pipeline/descriptor_set.h"
#include "kdes/pipeline/store_design_blocks.h"
#include "kdes/version.h"

namespace fs = std::filesystem;

namespace kdes::eval {
namespace {

/// The chosen descriptors in canonical order, checked against what the store holds.
std::vector<std::string> chooseDescriptors(const std::string& list,
                                           const std::vector<std::string>& stored,
                                           const nlohmann::json& store_config,
                                           const std::string& store_path) {
  std::vector<std::string> chosen;
  try {
    if (!list.empty())
      for (auto t : pipeline::parseDescriptorList(list))
        chosen.push_back(pipeline::descriptorName(t));
  } catch (const std::exception& e) {
    throw OptionError(e.what());
  }
  for (const auto& d : chosen)
    if (std::find(stored.begin(), stored.end(), d) == stored.end())
      throw std::invalid_argument(store_path + " has no " + d + " features (extracted: " +
                                  store_config.value("descriptors", "?") + ")");
  if (chosen.empty()) chosen = stored;
  try {  // canonical order (depth descriptors first), as in the papers' tables
    return pipeline::canonicalDescriptorNames(chosen);
  } catch (const std::exception& e) {
    // Only the store's own names can fail here (the option's were parsed above).
    throw std::invalid_argument(
        store_path + ": its features are not all descriptors this kdes knows (" + e.what() + ")");
  }
}

/// The classifier settings of the run: the options' block weights, seed and threads, the
/// store's power transform.
pipeline::ClassifierParams classifierFor(const StoreTrainingOptions& o,
                                         const std::vector<std::string>& chosen,
                                         const pipeline::FeatureStore& store,
                                         const std::string& store_path) {
  pipeline::ClassifierParams cp = o.classifier;
  if (o.block_weights == "auto") {
    cp.auto_block_weights = true;
    if (!o.block_weight_grid.empty()) {
      try {
        cp.block_weight_grid = pipeline::parseBlockWeightGrid(o.block_weight_grid);
      } catch (const std::exception& e) {
        throw OptionError(std::string("--block-weight-grid: ") + e.what());
      }
    }
  } else if (!o.block_weights.empty()) {
    try {
      cp.block_weights = pipeline::parseBlockWeights(o.block_weights, chosen);
    } catch (const std::exception& e) {
      throw OptionError(std::string("--block-weights: ") + e.what());
    }
  }
  if (!o.fusion_weight_grid.empty()) {
    try {
      cp.fusion_weight_grid = pipeline::parseFusionWeightGrid(o.fusion_weight_grid);
    } catch (const std::exception& e) {
      throw OptionError(std::string("--fusion-weight-grid: ") + e.what());
    }
  }
  cp.seed = o.seed;
  cp.threads = o.threads;
  cp.linear.rand_seed = static_cast<unsigned>(o.seed);
  if (!store.config.contains("config"))
    throw std::runtime_error(store_path + ": the store records no configuration");
  cp.power = pipeline::configFromJson(store.config.at("config")).power;
  return cp;
}

StoreTraining settle(pipeline::FeatureStore store, const std::string& store_path,
                     std::vector<std::string> chosen, const StoreTrainingOptions& o) {
  StoreTraining run;
  run.classifier = classifierFor(o, chosen, store, store_path);
  run.options = o;
  run.store_path = store_path;
  run.codebooks_path = (fs::path(store_path).parent_path() / "codebooks.h5").string();
  run.descriptors = std::move(chosen);
  run.store = std::move(store);
  run.model_path = o.model_path;
  if (o.protocol.empty() && run.model_path.empty())
    run.model_path = (fs::path(store_path).parent_path() / "model.h5").string();
  return run;
}

std::string thousands(std::uint64_t v) {
  std::string s = std::to_string(v);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

/// The label kinds a run trains on (its protocol's, and the model's).
std::vector<LabelKind> runLabels(const StoreTrainingOptions& o, bool with_model) {
  std::vector<LabelKind> kinds;
  if (!o.protocol.empty())
    kinds.push_back(o.protocol == "greedy" ? parseLabelKind(o.label.empty() ? "category" : o.label)
                                           : protocolLabel(parseProtocol(o.protocol)));
  if (with_model)
    kinds.push_back(o.label.empty() ? (kinds.empty() ? LabelKind::Category : kinds.front()) : parseLabelKind(o.label));
  return kinds;
}

/// The methods a run trains (each descriptor alone with a protocol, the combination with
/// --combine or a model of several descriptors).
std::vector<std::vector<std::string>> runMethods(const StoreTrainingOptions& o, const std::vector<std::string>& chosen,
                                                 bool with_model) {
  std::vector<std::vector<std::string>> m;
  if (!o.protocol.empty())
    for (const auto& d : chosen) m.push_back({d});
  if ((o.combine || with_model || o.protocol == "greedy") && chosen.size() > 1) m.push_back(chosen);
  if (with_model && chosen.size() == 1 && m.empty()) m.push_back(chosen);
  return m;
}

}  // namespace

StoreTraining openStoreTraining(const StoreTrainingOptions& options) {
  const fs::path dir(options.features);
  const fs::path store_path = fs::is_directory(dir) ? dir / "features.h5" : dir;
  if (!fs::exists(store_path))
    throw std::runtime_error(
        store_path.string() +
        ": no feature store (run kdes_extract first; an unfinished sharded run has none yet)");
  // The store is opened (archive, frames, failures, config checked) before the options are
  // checked against it; only the chosen descriptors' matrices are then read.
  const std::uint64_t limit = parseMemoryLimit(options.memory_limit);
  auto reader = std::make_shared<const pipeline::FeatureStoreReader>(store_path.string());
  std::vector<std::string> chosen = chooseDescriptors(options.descriptors, reader->descriptors(),
                                                      reader->metadata().config, store_path.string());
  // What the in-memory path needs, against the budget.
  const pipeline::FeatureStore& meta = reader->metadata();
  const bool with_model = options.protocol.empty() || !options.model_path.empty();
  std::vector<Eigen::Index> dims;
  for (const auto& d : chosen) dims.push_back(reader->dim(d));
  int classes = 2;
  std::vector<LabelKind> kinds;
  try {  // a bad protocol or label name is reported where it always was (evaluateStore, trainStoreModel)
    kinds = runLabels(options, with_model);
  } catch (const std::invalid_argument&) {
    kinds = {LabelKind::Instance};
  }
  for (const LabelKind k : kinds) {
    std::vector<std::string> names;
    for (const auto& f : meta.frames) names.push_back(labelOf(f, k));
    std::sort(names.begin(), names.end());
    classes = std::max(classes, static_cast<int>(std::unique(names.begin(), names.end()) - names.begin()));
  }
  const std::uint64_t budget = limit > 0 ? limit : autoMemoryBudget();
  const std::uint64_t need = inMemoryTrainingBytes(meta.size(), dims, classes, with_model);
  const std::string budget_text = formatBytes(budget) + (limit > 0 ? "" : ", auto: 80 % of MemAvailable");
  if (need <= budget || meta.size() == 0) {
    pipeline::FeatureStore store = reader->load(chosen);  // every run uses only these
    StoreTraining run = settle(std::move(store), store_path.string(), std::move(chosen), options);
    run.memory_budget = budget;
    run.in_memory_bytes = need;
    run.training_path = "training in memory (" + formatBytes(need) + " of a " + formatBytes(budget) + " budget" +
                        (limit > 0 ? "" : ", auto: 80 % of MemAvailable") + ")";
    return run;
  }
  // Out of core: every method must have a fixed design matrix.
  {
    StoreTraining probe_run = settle(meta, store_path.string(), chosen, options);
    const pipeline::ObjectClassifier probe(probe_run.classifier);
    for (const auto& m : runMethods(options, chosen, with_model))
      if (!probe.fixedDesign(m))
        throw std::invalid_argument(
            store_path.string() + ": the run needs about " + formatBytes(need) + " in memory, more than the " +
            "--memory-limit budget (" + budget_text + "), and out of core trains only linear SVMs on fixed design " +
            "matrices: not a covariance block, --block-weights auto or --combination late-fusion (raise " +
            "--memory-limit or choose fewer descriptors)");
  }
  std::uint64_t total_dim = 0;
  for (const Eigen::Index d : dims) total_dim += static_cast<std::uint64_t>(d);
  const std::uint64_t fixed = learning::blockedDualCDStateBytes(total_dim, classes, meta.size(),
                                                                options.classifier.linear.bias >= 0);
  const std::uint64_t per_row = pipeline::StoreDesignBlocks::bytesPerRow(dims);
  if (budget < fixed + per_row)
    throw std::invalid_argument("--memory-limit " + formatBytes(budget) +
                                " is too small for even one row block: training out of core needs at least " +
                                formatBytes(fixed + per_row) + " (" + std::to_string(fixed + per_row) +
                                " bytes: the solver's state " + formatBytes(fixed) + " and one row of " +
                                formatBytes(per_row) + "); in memory it would need " + formatBytes(need));
  const long n = static_cast<long>(meta.size());
  const long rows = static_cast<long>(std::min<std::uint64_t>((budget - fixed) / per_row, static_cast<std::uint64_t>(n)));
  // Row reads are not checksummed: each chosen descriptor is verified once, streamed.
  for (const auto& d : chosen) reader->verify(d, rows);
  StoreTraining run = settle(meta, store_path.string(), std::move(chosen), options);
  run.memory_budget = budget;
  run.in_memory_bytes = need;
  run.blocks_from = reader;
  run.block_rows = rows;
  run.row_blocks = static_cast<std::size_t>((n + rows - 1) / rows);
  run.training_path = "training out of core: " + thousands(run.row_blocks) + " row block" +
                      (run.row_blocks == 1 ? "" : "s") + " of " + thousands(static_cast<std::uint64_t>(rows)) +
                      " rows (budget " + budget_text + "; in memory it would need " + formatBytes(need) + ")";
  return run;
}

StoreTraining storeTraining(pipeline::FeatureStore store, const std::string& store_path,
                            const StoreTrainingOptions& options) {
  std::vector<std::string> stored;
  for (const auto& [name, m] : store.features) stored.push_back(name);
  std::vector<std::string> chosen =
      chooseDescriptors(options.descriptors, stored, store.config, store_path);
  for (const auto& name : stored)
    if (std::find(chosen.begin(), chosen.end(), name) == chosen.end()) store.features.erase(name);
  return settle(std::move(store), store_path, std::move(chosen), options);
}

EvaluationReport evaluateStore(StoreTraining& run) {
  const StoreTrainingOptions& o = run.options;
  EvaluationOptions eo;
  eo.protocol = o.protocol;
  eo.label = parseLabelKind(o.label.empty() ? "category" : o.label);
  eo.splits.trials = o.trials;
  eo.splits.seed = o.seed;
  eo.splits.max_categories = o.max_categories;
  eo.descriptors = run.descriptors;
  eo.combine = o.combine;
  eo.classifier = run.classifier;
  eo.train_cv = o.train_cv;
  eo.only_split = o.only_split;
  eo.log = o.log;
  if (run.blocks_from) {  // out of core: from the store file, block by block
    eo.blocks_from = run.blocks_from.get();
    eo.block_rows = run.block_rows;
    EvaluationReport rep = evaluate(run.store, eo);
    rep.memory_budget = run.memory_budget;
    return rep;
  }
  // Without a model to train afterwards the store's features may be consumed: the
  // combination then trains on one design matrix built in their place (half the memory).
  return run.model_path.empty() ? evaluate(std::move(run.store), eo) : evaluate(run.store, eo);
}

TrainedModel trainStoreModel(StoreTraining& run) {
  const StoreTrainingOptions& o = run.options;
  std::string label = o.label;
  if (label.empty())
    label = o.protocol.empty()
                ? "category"
                : labelKindName(protocolLabel(o.protocol == "greedy" ? Protocol::Category
                                                                     : parseProtocol(o.protocol)));
  if (run.descriptors.size() > 1 && !o.combine && o.notice)
    o.notice("several descriptors chosen; the saved model combines them (" +
             std::to_string(run.descriptors.size()) + " blocks)");
  TrainOptions to;
  to.label = parseLabelKind(label);
  to.descriptors = run.descriptors;
  to.classifier = run.classifier;
  to.record = {{"features", fs::absolute(run.store_path).string()},
               {"kdes_version", std::string("kdes ") + KDES_VERSION_STRING}};
  if (!o.protocol.empty()) to.record["evaluated_with"] = o.protocol;
  to.log = o.notice;
  TrainedModel out{run.blocks_from ? trainRecognizerBlocks(*run.blocks_from, run.block_rows, run.codebooks_path, to)
                                   : trainRecognizer(run.store, run.codebooks_path, to),
                   label, run.store.size(), run.model_path};
  if (!out.path.empty()) out.recognizer.save(out.path);
  return out;
}

void writeMetricsJson(const EvaluationReport& report, const std::string& path) {
  io::writeFileAtomically(path, toJson(report).dump(2) + "\n");
}

}  // namespace kdes::eval
