#pragma once
// Shared by the kdes command-line tools: exit codes, messages, dataset selection flags.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "kdes/frames/dataset.h"
#include "kdes/version.h"

namespace kdes::app {

// Exit codes of every kdes tool (docs/cli.md).
constexpr int kOk = 0;
constexpr int kUsage = 1;
constexpr int kInputError = 2;
constexpr int kPartialFailure = 3;

inline std::string versionString() { return std::string("kdes ") + KDES_VERSION_STRING; }

inline void setupApp(CLI::App& app) {
  app.set_version_flag("--version", versionString());
  app.get_formatter()->column_width(34);
}

/// Parses; returns -1 to continue, or the exit code (0 for --help/--version, 1 for errors).
inline int parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e), kOk;
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e), kOk;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kUsage;
  }
  return -1;
}

/// The frame-selection options of every tool that reads a dataset folder (one definition,
/// so they parse alike everywhere): comma-separated lists or repeated options
/// ("--instance apple_1,ball_1" = "--instance apple_1 --instance ball_1"); each option
/// takes exactly one argument, so "--instance apple_1 DATASET_DIR" leaves the folder
/// positional.
struct DatasetFlags {
  kdes::frames::DatasetFilter filter;
  void add(CLI::App& app) {
    app.add_option("--subsample", filter.subsample, "keep every K-th frame of each video (the papers use 5)")
        ->check(CLI::PositiveNumber);
    app.add_option("--category", filter.categories, "only these categories (comma-separated or repeated)")
        ->delimiter(',')
        ->allow_extra_args(false);
    app.add_option("--instance", filter.instances, "only these instances, e.g. apple_1,ball_1")
        ->delimiter(',')
        ->allow_extra_args(false);
    app.add_option("--video", filter.videos, "only these videos (1, 2, 4)")->delimiter(',')->allow_extra_args(false);
  }
  bool any() const { return !filter.categories.empty() || !filter.instances.empty() || !filter.videos.empty(); }

  /// What an empty selection means, for the message: each filter value that matches no
  /// frame of `scanned` ("no frame matches --instance apple_9"), or the filters together,
  /// or a folder without frames.
  std::string whyEmpty(const kdes::frames::Dataset& scanned) const {
    if (scanned.empty())
      return scanned.root() +
             ": no frames found (expected <category>_<instance>_<video>_<frame>_depthcrop.png files, in "
             "category/instance folders or a flat folder)";
    std::string msg;
    auto check = [&](const char* flag, const auto& wanted, auto has) {
      for (const auto& w : wanted)
        if (!has(w)) {
          std::ostringstream v;
          v << w;
          msg += std::string(msg.empty() ? "" : "; ") + "no frame matches " + flag + " " + v.str();
        }
    };
    const auto cats = scanned.categories(), insts = scanned.instances();
    check("--category", filter.categories,
          [&](const std::string& c) { return std::find(cats.begin(), cats.end(), c) != cats.end(); });
    check("--instance", filter.instances,
          [&](const std::string& i) { return std::find(insts.begin(), insts.end(), i) != insts.end(); });
    check("--video", filter.videos, [&](int v) {
      for (const auto& e : scanned.entries())
        if (e.id.video == v) return true;
      return false;
    });
    if (msg.empty()) msg = "no frame matches the filters together (each matches some frame on its own)";
    return scanned.root() + ": " + msg + " (" + std::to_string(scanned.size()) + " frames in the folder)";
  }

  /// Scans `root` and applies the filters; `malformed` (when given) sees each file whose
  /// name does not parse, before the check. Throws (frames::FrameError for a missing root,
  /// std::runtime_error with whyEmpty()'s message when nothing is selected).
  kdes::frames::Dataset select(const std::string& root,
                           const std::function<void(const std::string&)>& malformed = {}) const {
    const kdes::frames::Dataset scanned = kdes::frames::Dataset::scan(root);
    if (malformed)
      for (const auto& m : scanned.malformed()) malformed(m);
    kdes::frames::Dataset ds = scanned.filtered(filter);
    if (ds.empty()) throw std::runtime_error(whyEmpty(scanned));
    return ds;
  }
};

inline bool stderrIsTty() { return ::isatty(2) != 0; }

}  // namespace kdes::app
