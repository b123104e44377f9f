// kdes_extract: frames of an RGB-D Object Dataset folder -> a feature store.
// Stage 1 learns the codebooks (or takes them from --codebooks), stage 2 pools every
// frame's local descriptors into object-level features (resumable, shardable).
#include <omp.h>

#include <filesystem>
#include <set>

#include "app_common.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/extraction.h"
#include "kdes/pipeline/extractor.h"

namespace fs = std::filesystem;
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
    dataset = ds_flags.select(root, [](const std::string& m) { std::cerr << "kdes_extract: warning: not a frame file: " << m << "\n"; });
  } catch (const std::exception& e) {
    err(e.what());
    return app::kInputError;
  }
  // Depth-only data asked for the (colour) default covariance set: the depth-only set, said;
  // then whatever still needs colour that the data lacks is refused up front.
  if (const std::string note = pipeline::adaptCovarianceToDataset(config, types, dataset); !note.empty())
    std::cerr << "kdes_extract: " << note << "\n";
  if (const std::string why = pipeline::missingColorReason(types, config, dataset); !why.empty()) {
    err(root + ": " + why);
    return app::kInputError;
  }
  if (threads > 0) omp_set_num_threads(threads);
  const fs::path out_dir(out);
  const std::string codebook_path = (out_dir / "codebooks.h5").string();
  const nlohmann::json stored_config = {{"descriptors", pipeline::joinDescriptorNames(types)},
                                        {"config", pipeline::toJson(config)}};
  auto log = [](const std::string& m) { std::cerr << m << (m.empty() || m[0] != '\r' ? "\n" : ""); };

  try {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (!fs::is_directory(out_dir)) {
      err(out + ": cannot create the output folder" + (ec ? ": " + ec.message() : ""));
      return app::kInputError;
    }
    pipeline::LocalExtractor local(config, types);
    pipeline::Codebooks books;
    // Codebooks made for other descriptors (a superset) serve if every descriptor asked for
    // here has its codebook made with the same parameters (pipeline::codebookMismatch).
    auto codebooksMatch = [&](const io::ModelArchive& a) {
      if (!a.contains("config"))
        throw std::runtime_error(a.source() + ": not a codebook file of kdes_extract (no config entry)");
      if (const std::string why = pipeline::codebookMismatch(a.getJson("config"), types, config); !why.empty())
        throw std::runtime_error(a.source() + ": the codebooks do not fit this run: " + why);
    };
    if (!codebooks_from.empty()) {
      const fs::path from = fs::is_directory(codebooks_from) ? fs::path(codebooks_from) / "codebooks.h5" : fs::path(codebooks_from);
      io::ModelArchive a = io::ModelArchive::load(from.string());
      codebooksMatch(a);
      books = pipeline::loadCodebooks(a, types, config);
      if (fs::absolute(from) != fs::absolute(codebook_path)) a.save(codebook_path);
      std::cerr << "codebooks: taken from " << from.string() << "\n";
    } else if (fs::exists(codebook_path)) {
      io::ModelArchive a = io::ModelArchive::load(codebook_path);
      codebooksMatch(a);
      books = pipeline::loadCodebooks(a, types, config);
      std::cerr << "codebooks: reusing " << codebook_path << "\n";
    } else if (stage == "features" || stage == "parts" || stage == "merge") {
      err(codebook_path + ": no codebooks yet (run with --stage codebooks or all first, or pass --codebooks)");
      return app::kInputError;
    } else {
      pipeline::CodebookOptions co;
      co.threads = threads;
      co.log = log;
      books = pipeline::learnCodebooks(dataset, local, co);
      io::ModelArchive a;
      a.putString("store/kind", "kdes-codebooks");
      a.putJson("config", stored_config);
      pipeline::saveCodebooks(a, books);
      a.save(codebook_path);
      std::cerr << "codebooks: saved " << codebook_path << "\n";
    }
    if (stage == "codebooks") return app::kOk;

    pipeline::FeatureExtractor extractor(config, types, std::move(books));
    pipeline::ExtractionOptions eo;
    eo.output_dir = out;
    eo.threads = threads;
    eo.shard_index = shard_index;
    eo.shard_count = shard_count;
    eo.fail_on_error = on_error == "fail";
    eo.batch_size = batch;
    eo.describe = stage != "merge";
    eo.merge = stage != "parts";
    eo.config = stored_config;
    eo.progress_tty = app::stderrIsTty();
    eo.log = log;
    const auto sum = pipeline::runExtraction(dataset, [&](const frames::RGBDFrame& f) { return extractor(f); }, eo);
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
      const auto store = pipeline::FeatureStore::load(sum.store_path);
      for (const auto& [name, m] : store.features) {
        for (bool inst : {false, true}) {
          const std::string p = (out_dir / (name + (inst ? ".instance" : ".category") + ".libsvm")).string();
          store.exportLibsvm(p, {name}, inst);
          std::cout << p << "\n";
        }
      }
    }
    if (sum.failed_total > 0 && sum.failed_total == sum.total) {
      err("no frame could be described (" + std::to_string(sum.total) + " failed; reasons in the store's failures/)");
      return app::kInputError;
    }
    return sum.failed_total ? app::kPartialFailure : app::kOk;
  } catch (const std::exception& e) {
    err(e.what());
    return app::kInputError;
  }
}
