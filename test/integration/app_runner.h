#pragma once
// The integration tests' way of running a built app: runApp (fault_runner.h) with each
// run's output in its own log file, where a hang (past the timeout) or a crash (a signal)
// fails the test; and reading what it wrote. A fixture holds one, declared after the folder it logs
// into:
//   kdes::test::TempDir tmp_;
//   kdes::test::AppRunner run{tmp_.path()};
//   ... const RunResult r = run("kdes_train", {...});
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "fault_runner.h"

namespace kdes::test {

struct AppRunner {
  std::filesystem::path log_dir;  ///< log-<n>.txt of the n-th run
  double timeout_s = 300;         ///< generous for sanitizer builds; a hang fails, never blocks
  int runs = 0;

  RunResult operator()(const std::string& app, const std::vector<std::string>& args) {
    const std::filesystem::path log = log_dir / ("log-" + std::to_string(runs++) + ".txt");
    RunOptions o;
    o.timeout_s = timeout_s;
    RunResult r = runApp(app, args, log, o);
    EXPECT_FALSE(r.timed_out) << app << " hung: " << r.output;
    EXPECT_EQ(r.signal, 0) << app << " crashed (signal " << r.signal << "): " << r.output;
    return r;
  }
};

/// The bytes of a file an app wrote ("" when it is missing).
inline std::string readAll(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// The lines of an app's output or file.
inline std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace kdes::test
