#pragma once
// Shared by the kdes command-line tools: exit codes, messages, dataset selection flags.
#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>
#include <string>
#include <unistd.h>

#include "kdes/eval/frame_selection.h"
#include "kdes/eval/option_error.h"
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
  /// The selected frames of `root` (eval::selectFrames; its errors name these options).
  kdes::frames::Dataset select(const std::string& root,
                           const std::function<void(const std::string&)>& malformed = {}) const {
    return kdes::eval::selectFrames(root, filter, malformed);
  }
};

/// The exit code of a tool's work `body` (a callable returning one), or for an exception its
/// message as "<tool>: <what>" on stderr and kUsage for eval::OptionError (a malformed
/// option value), kInputError for any other.
template <class Body>
int exitCodeOf(const char* tool, Body&& body) {
  try {
    return body();
  } catch (const kdes::eval::OptionError& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return kUsage;
  } catch (const std::exception& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return kInputError;
  }
}

inline bool stderrIsTty() { return ::isatty(2) != 0; }

}  // namespace kdes::app
