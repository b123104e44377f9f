// kdes_extract: frames of an RGB-D Object Dataset folder -> a feature store.
// Stage 1 learns the codebooks (or takes them from --codebooks), stage 2 pools every
// frame's local descriptors into object-level features (resumable, shardable).
#include <omp.h>

#include "app_common.h"
#include "kdes/pipeline/store_extraction.h"

using namespace kdes;

int main(int argc, char** argv) {
  CLI::App app{"Extract object-level features from an RGB-D Object Dataset folder into a feature store"};
  app::setupApp(app);
  app.footer(
      "Examples:\n"
      "  kdes_extract data/synthetic -o out/features --descriptors depth,covariance\n"
      "  kdes_extract rgbd-dataset -o feats --descriptors all --subsample 5 --threads 8\n"
      "  # on n machines (Slurm array job: --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT):\n"
      "  kdes_extract rgbd-dataset -o feats --stage codebooks\n"
      "  kdes_extract rgbd-dataset -o feats --shard 3/8   # the run that completes the set merges\n"
      "Exit codes: 0 ok, 1 usage, 2 input error, 3 some frames were skipped (listed in the store).");
  std::string root, out, descriptors = "depth", codebooks_from, on_error = "skip", export_fmt, shard, stage = "all",
                     config_file;
  int threads = 0, batch = 32;
  bool object_only = false;
  app::DatasetFlags ds_flags;
  app.add_option("DATASET_DIR", root, "dataset root (category/instance/<frame files>) or a flat folder")->required();
  app.add_option("-o,--output", out, "output folder (features.h5, codebooks.h5, parts/)")->required();
  app.add_option("--descriptors", descriptors,
                 "comma-separated: depth-gradient, depth-lbp, size, kpca, spin, rgb-gradient, rgb-lbp, color, "
                 "covariance, or groups depth, rgb, all")
      ->capture_default_str();
  ds_flags.add(app);
  app.add_option("--threads", threads, "threads (0 = all cores)");
  app.add_option("--shard", shard, "I/N: process the I-th of N deterministic parts of the dataset (1-based)");
  app.add_option("--codebooks", codebooks_from, "take the codebooks from FROM_DIR/codebooks.h5 instead of learning them");
  app.add_option("--on-error", on_error, "skip a bad frame (reported) or stop at it")
      ->check(CLI::IsMember({"skip", "fail"}))
      ->capture_default_str();
  app.add_option("--export", export_fmt, "also write the features in a text format")->check(CLI::IsMember({"libsvm"}));
  app.add_option("--stage", stage,
                 "codebooks: only learn the codebooks; features: require them; all: both; parts: features "
                 "without the final merge; merge: only the merge (every frame must be in a part)")
      ->check(CLI::IsMember({"all", "codebooks", "features", "parts", "merge"}))
      ->capture_default_str();
  app.add_option("--config", config_file, "JSON (or .yaml/.yml YAML) file of parameters (defaults: the reference package's)");
  app.add_flag("--object-only", object_only,
               "describe the object only (depth and colour outside the mask missing, the crop cut to the "
               "object): features of a frame and of its segmented point cloud (.pcd) then agree; "
               "config key object_only.enabled (off: the whole crop, background included, as the package)");
  app.add_option("--batch", batch, "frames per part file (the unit of resumption)")->check(CLI::PositiveNumber);
  if (int rc = app::parse(app, argc, argv); rc >= 0) return rc;

  auto err = [](const std::string& m) { std::cerr << "kdes_extract: " << m << "\n"; };
  pipeline::PipelineConfig config;
  std::vector<pipeline::DescriptorType> types;
  int shard_index = 0, shard_count = 1;
  try {
    types = pipeline::parseDescriptorList(descriptors);
    if (!shard.empty()) pipeline::parseShard(shard, shard_index, shard_count);
  } catch (const std::exception& e) {
    err(e.what());
    return app::kUsage;
  }
  frames::Dataset dataset;
  try {
    if (!config_file.empty()) config = pipeline::loadConfigFile(config_file);
    if (object_only) config.object_only.enabled = true;
    dataset = ds_flags.select(root, [](const std::string& m) { std::cerr << "kdes_extract: warning: not a frame file: " << m << "\n"; });
  } catch (const std::exception& e) {
    err(e.what());
    return app::kInputError;
  }
  if (threads > 0) omp_set_num_threads(threads);
  auto log = [](const std::string& m) { std::cerr << m << (m.empty() || m[0] != '\r' ? "\n" : ""); };

  return app::exitCodeOf("kdes_extract", [&] {
    pipeline::StoreExtractionOptions so;
    so.codebooks_from = codebooks_from;
    so.stage = stage;
    so.notice = err;
    pipeline::ExtractionOptions& eo = so.features;
    eo.output_dir = out;
    eo.threads = threads;
    eo.shard_index = shard_index;
    eo.shard_count = shard_count;
    eo.fail_on_error = on_error == "fail";
    eo.batch_size = batch;
    eo.progress_tty = app::stderrIsTty();
    eo.log = log;
    const pipeline::StoreExtractionResult run = pipeline::extractStore(dataset, config, types, so);
    if (!run.features_run) return app::kOk;
    const pipeline::ExtractionSummary& sum = run.summary;
    if (eo.progress_tty) std::cerr << "\n";
    std::cerr << "summary: " << sum.computed << " frames described, " << sum.failed << " skipped, "
              << sum.already_done << " already done, in " << static_cast<int>(sum.seconds) << " s ("
              << (sum.seconds > 0 ? sum.computed / sum.seconds : 0.0) << " frames/s)\n";
    if (sum.stopped_on_error) {
      err("stopped at the first bad frame (--on-error fail); completed frames are kept, rerun to resume");
      return app::kInputError;
    }
    if (!sum.merged && stage == "merge") {
      err(out + ": " + std::to_string(sum.missing) + " of " + std::to_string(sum.total) +
          " frames are in no part yet (run the missing shards first); features.h5 not written");
      return app::kInputError;
    }
    if (!sum.merged) {
      std::cerr << "shard " << shard_index + 1 << "/" << shard_count
                << (stage == "parts" ? " done; run --stage merge once every shard is done\n"
                                     : " done; features.h5 is written by the run that completes the set\n");
      return sum.failed ? app::kPartialFailure : app::kOk;
    }
    std::cout << sum.store_path << "\n";
    // Text exports of an earlier store are out of step with the new one: removed (and
    // rewritten below when --export asks for them).
    for (const auto& p : pipeline::removeStaleExports(out)) std::cerr << "removed stale export " << p << "\n";
    if (export_fmt == "libsvm") {
      std::cerr << "export: raw values of the store (EMK vectors and log-covariance vectors, NOT transformed; "
                   "kdes_train's classifier applies sign(x)|x|^" << config.power
                << " to EMK values and standardises covariance, then l2-normalises each block when combining)\n";
      for (const auto& p : pipeline::exportLibsvmFiles(sum.store_path, out)) std::cout << p << "\n";
    }
    if (sum.failed_total > 0 && sum.failed_total == sum.total) {
      err("no frame could be described (" + std::to_string(sum.total) + " failed; reasons in the store's failures/)");
      return app::kInputError;
    }
    return sum.failed_total ? app::kPartialFailure : app::kOk;
  });
}
