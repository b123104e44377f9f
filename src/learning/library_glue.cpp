#include "library_glue.h"

#include <algorithm>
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

std::vector<int> checkTrainingData(const char* who, const Eigen::MatrixXf& X,
                                   const std::vector<int>& labels) {
  if (X.cols() == 0 || X.rows() == 0)
    throw std::invalid_argument(std::string(who) + ": no training samples");
  if (static_cast<std::size_t>(X.cols()) != labels.size())
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(X.cols()) +
                                " samples (columns) but " + std::to_string(labels.size()) +
                                " labels");
  if (!X.allFinite())
    throw std::invalid_argument(std::string(who) + ": the training features contain NaN or Inf");
  std::vector<int> classes(labels);
  std::sort(classes.begin(), classes.end());
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  if (classes.size() < 2)
    throw std::invalid_argument(std::string(who) + ": need at least two classes, got " +
                                std::to_string(classes.size()));
  return classes;
}

std::vector<int> checkTrainingData(const char* who, const Eigen::MatrixXf& X,
                                   const std::vector<Eigen::Index>& columns,
                                   const std::vector<int>& labels) {
  if (columns.empty() || X.rows() == 0)
    throw std::invalid_argument(std::string(who) + ": no training samples");
  if (columns.size() != labels.size())
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(columns.size()) +
                                " samples (columns) but " + std::to_string(labels.size()) +
                                " labels");
  for (const Eigen::Index c : columns) {
    if (c < 0 || c >= X.cols())
      throw std::invalid_argument(std::string(who) + ": sample column " + std::to_string(c) +
                                  " is outside the matrix's " + std::to_string(X.cols()) +
                                  " columns");
    if (!X.col(c).allFinite())
      throw std::invalid_argument(std::string(who) + ": the training features contain NaN or Inf");
  }
  std::vector<int> classes(labels);
  std::sort(classes.begin(), classes.end());
  classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  if (classes.size() < 2)
    throw std::invalid_argument(std::string(who) + ": need at least two classes, got " +
                                std::to_string(classes.size()));
  return classes;
}

}  // namespace kdes::learning::detail
