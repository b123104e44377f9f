#pragma once
// Runs a built kdes app in a child process (fork + exec) for the integration tests:
// output captured to a file, optional file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored so
// writes fail with EFBIG as on a full disk), optional SIGKILL after a delay or once a
// folder holds N part files, and a timeout (a hang is a failure, never a stuck suite).
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_utils.h"

namespace kdes::test {

/// Where the apps of this build are (KDES_APPS_DIR overrides, e.g. to test another build).
inline std::filesystem::path appPath(const std::string& name) {
  if (const char* d = std::getenv("KDES_APPS_DIR")) return std::filesystem::path(d) / name;
  return std::filesystem::path(KDES_BINARY_DIR) / "apps" / name;
}

#define KDES_REQUIRE_APP(name) \
  KDES_REQUIRE(std::filesystem::exists(::kdes::test::appPath(name)), "app not built: " << ::kdes::test::appPath(name))

struct RunOptions {
  long file_size_limit = 0;          ///< bytes; 0 = none
  int kill_after_ms = -1;            ///< SIGKILL after this many milliseconds
  int kill_after_parts = -1;         ///< SIGKILL once `parts_dir` holds this many part-*.h5
  std::filesystem::path parts_dir;
  double timeout_s = 300;            ///< SIGKILL and report a hang after this long
  std::string input;                 ///< if not empty, a file given as stdin
};

struct RunResult {
  int exit_code = -1;     ///< when it exited normally
  int signal = 0;         ///< when a signal ended it
  bool killed = false;    ///< by us (kill_after_*)
  bool timed_out = false;
  double seconds = 0;
  std::string output;     ///< stdout and stderr interleaved
};

inline int countParts(const std::filesystem::path& dir) {
  std::error_code ec;
  int n = 0;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind("part-", 0) == 0 && it->path().extension() == ".h5") ++n;
  }
  return n;
}

inline RunResult runApp(const std::string& app, const std::vector<std::string>& args,
                        const std::filesystem::path& log_file, const RunOptions& o = {}) {
  const std::string exe = appPath(app).string();
  std::vector<std::string> all{exe};
  all.insert(all.end(), args.begin(), args.end());
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    const int in = ::open(o.input.empty() ? "/dev/null" : o.input.c_str(), O_RDONLY);
    if (in >= 0) ::dup2(in, 0);
    if (o.file_size_limit > 0) {
      ::signal(SIGXFSZ, SIG_IGN);  // ignored dispositions survive exec: writes get EFBIG
      rlimit r{static_cast<rlim_t>(o.file_size_limit), static_cast<rlim_t>(o.file_size_limit)};
      ::setrlimit(RLIMIT_FSIZE, &r);
    }
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  RunResult r;
  if (pid < 0) return r;
  int status = 0;
  bool sent = false;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    bool kill_now = false;
    if (o.kill_after_ms >= 0 && ms >= o.kill_after_ms) kill_now = true;
    if (o.kill_after_parts >= 0 && countParts(o.parts_dir) >= o.kill_after_parts) kill_now = true;
    if (ms > o.timeout_s * 1000) {
      r.timed_out = true;
      kill_now = true;
    }
    if (kill_now) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      sent = !r.timed_out;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.killed = sent && r.signal == SIGKILL;  // it may have finished just before the kill
  std::ifstream f(log_file);
  std::stringstream ss;
  ss << f.rdbuf();
  r.output = ss.str();
  return r;
}

}  // namespace kdes::test
