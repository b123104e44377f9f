#pragma once
// Private helper of the learning layer: calling liblinear and libsvm. Their print hooks and
// the C library's rand() they draw from are process-global, so every call that trains
// holds libraryMutex(); what they print is captured per thread into a TrainingReport.
#include <cstdlib>
#include <mutex>
#include <string>

#include "kdes/learning/linear_svm.h"  // TrainingReport

namespace kdes::learning::detail {

std::mutex& libraryMutex();

/// The print hook installed in both libraries: appends to the calling thread's capture
/// buffer (and echoes to stderr when that capture is verbose, or when there is none).
void printHook(const char* s);

/// Routes the calling thread's library output into a buffer while alive.
class OutputCapture {
 public:
  explicit OutputCapture(bool verbose);
  ~OutputCapture();
  OutputCapture(const OutputCapture&) = delete;
  OutputCapture& operator=(const OutputCapture&) = delete;
  const std::string& text() const { return buffer_; }

 private:
  std::string buffer_;
  std::string* previous_;
  bool previous_verbose_;
};

/// Fills log / warnings / converged from a library log.
void fillReport(const std::string& log, TrainingReport& report);

/// The library's hook setter: liblinear's set_print_string_function or libsvm's
/// svm_set_print_string_function.
using PrintHookSetter = void (*)(void (*)(const char*));

/// Runs train() under the library lock with the print hook installed and rand() seeded
/// by srand(seed), as the libraries' command-line tools start; returns what it printed.
template <typename Train>
TrainingReport trainLocked(PrintHookSetter set_print, bool verbose, unsigned seed, Train&& train) {
  std::lock_guard<std::mutex> lock(libraryMutex());
  OutputCapture capture(verbose);
  set_print(&printHook);
  std::srand(seed);
  train();
  TrainingReport report;
  fillReport(capture.text(), report);
  return report;
}

}  // namespace kdes::learning::detail
