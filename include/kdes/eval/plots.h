#pragma once
// PNG plots for reports, drawn with OpenCV (no plotting dependency): a confusion matrix
// heat map and line plots with error bars. Files are written atomically (temporary name
// + rename). Throws std::runtime_error naming the file when it cannot be written.
#include <string>
#include <vector>

#include "kdes/eval/metrics.h"
#include "kdes/io/atomic_file.h"

namespace kdes::eval {

/// \brief Row-normalised confusion matrix (true class rows, predicted columns), counts printed
/// in the cells when the matrix is small enough to read them.
/// \param path the PNG file, written atomically.
/// \param c the confusion matrix.
/// \param title the plot's title.
/// \throws std::invalid_argument for an empty matrix.
/// \throws std::runtime_error naming the file when it cannot be encoded or written.
void writeConfusionPng(const std::string& path, const Confusion& c, const std::string& title);

/// \brief One line of a line plot.
struct Series {
  /// \brief Legend name.
  std::string name;
  /// \brief Point coordinates (same size).
  std::vector<double> x, y;
  std::vector<double> err;  ///< optional error bar half-heights (same size as y, or empty)
};

/// \brief Line plot of one or more series; y axis fixed to [y_min, y_max] when y_max > y_min.
/// \param path the PNG file, written atomically.
/// \param x_labels when given, replaces the numeric x tick labels (one per x of the first series).
/// \throws std::invalid_argument when `series` is empty.
/// \throws std::runtime_error naming the file when it cannot be encoded or written.
void writeLinePlotPng(const std::string& path, const std::string& title, const std::string& x_label,
                      const std::string& y_label, const std::vector<Series>& series, double y_min = 0,
                      double y_max = 100, const std::vector<std::string>& x_labels = {});

}  // namespace kdes::eval
