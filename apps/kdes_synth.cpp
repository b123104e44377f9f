// kdes_synth: writes a synthetic RGB-D Object Dataset (simple shapes on a turntable,
// Kinect-like depth) in the dataset's category/instance/<frame files> layout.
// All the work is in kdes/synth/generator.h; this file parses flags and reports.
// Exit codes: 0 ok, 1 usage, 2 input/output error.
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>

#include "kdes/synth/generator.h"
#include "kdes/version.h"

int main(int argc, char** argv) {
  CLI::App app{"Generate a synthetic RGB-D Object Dataset (category/instance/<cat>_<inst>_<video>_<frame>_*)"};
  app.footer(
      "Videos 1, 2, 4 are filmed at 30, 45, 60 deg elevation; each is one turntable revolution.\n"
      "Categories: sphere, box, cylinder, cone, torus, mug, snowman.\n"
      "Examples:\n"
      "  kdes_synth synth_out                        # all categories, 3 instances, 12 frames/rev\n"
      "  kdes_synth data/synthetic --seed 2011 --frames-per-revolution 5 \\\n"
      "      --categories sphere box cylinder cone torus mug --force\n"
      "  kdes_synth synth_big --instances-per-category 4 --frames-per-revolution 36 --distance 1.0\n"
      "Exit codes: 0 ok, 1 usage, 2 input/output error (e.g. files exist without --force).");
  std::string out_dir;
  kdes::synth::GeneratorOptions opt;
  bool force = false, quiet = false;
  app.add_option("OUT_DIR", out_dir, "output dataset root (created if needed)")->required();
  app.add_option("--seed", opt.seed, "seed of the catalogue jitter and the sensor noise")->capture_default_str();
  app.add_option("--frames-per-revolution", opt.frames_per_revolution, "frames per video (one revolution)")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  app.add_option("--categories", opt.categories, "only these categories (default: all)");
  app.add_option("--instances-per-category", opt.instances_per_category, "instances per category")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--distance", opt.distance_m, "camera distance to the object centre (m)")
      ->check(CLI::Range(0.3, 5.0))
      ->capture_default_str();
  app.add_flag("--force", force, "overwrite existing frame files");
  app.add_flag("--quiet", quiet, "print nothing on success");
  app.set_version_flag("--version", std::string("kdes ") + KDES_VERSION_STRING);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  opt.overwrite = force;

  const auto t0 = std::chrono::steady_clock::now();
  kdes::synth::GeneratorReport report;
  try {
    report = kdes::synth::writeDataset(out_dir, opt);
  } catch (const std::invalid_argument& e) {
    std::cerr << "kdes_synth: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "kdes_synth: " << e.what() << "\n";
    return 2;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet)
    std::cout << "kdes_synth: wrote " << report.frames << " frames (" << report.files << " files, "
              << report.bytes / 1024 << " KiB) to " << out_dir << " in " << secs << " s\n";
  return 0;
}
