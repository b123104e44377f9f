// Calling liblinear and libsvm: the lock and the print capture (see library_calls.h).
#include "library_calls.h"

#include <cstdio>
#include <sstream>

namespace kdes::learning::detail {
namespace {
thread_local std::string* t_sink = nullptr;
thread_local bool t_verbose = false;
}  // namespace

std::mutex& libraryMutex() {
  static std::mutex m;
  return m;
}

void printHook(const char* s) {
  if (t_sink) *t_sink += s;
  if (t_verbose || !t_sink) std::fputs(s, stderr);
}

OutputCapture::OutputCapture(bool verbose) : previous_(t_sink), previous_verbose_(t_verbose) {
  t_sink = &buffer_;
  t_verbose = verbose;
}

OutputCapture::~OutputCapture() {
  t_sink = previous_;
  t_verbose = previous_verbose_;
}

void fillReport(const std::string& log, TrainingReport& report) {
  report.log = log;
  report.warnings.clear();
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.find("WARNING") != std::string::npos) report.warnings.push_back(line);
  report.converged = log.find("reaching max number of iterations") == std::string::npos;
}

}  // namespace kdes::learning::detail
