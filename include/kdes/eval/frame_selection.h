#pragma once
// The frames a tool works on: a dataset folder scanned and filtered (frames::DatasetFilter),
// and, when that selects nothing, why, in the words of the tools' filter options
// ("no frame matches --instance apple_9").
#include <functional>
#include <string>

#include "kdes/frames/dataset.h"

namespace kdes::eval {

/// \brief True when the filter restricts categories, instances or videos (not only --subsample).
bool restrictsFrames(const frames::DatasetFilter& filter);

/// \brief What an empty selection of `scanned` means, in the words of the tools' options.
/// \param scanned the unfiltered dataset.
/// \param filter the filter that selected nothing.
/// \return each filter value that matches no frame
/// ("no frame matches --instance apple_9"), or the filters together, or a folder without
/// frames; prefixed with the root and followed by the folder's frame count.
std::string whyNoFrames(const frames::Dataset& scanned, const frames::DatasetFilter& filter);

/// \brief Scans `root` and applies `filter`.
/// \param root the dataset folder.
/// \param filter the selection.
/// \param malformed (when given) sees each file whose name
/// does not parse, before the check.
/// \return the selected frames (never empty).
/// \throws frames::FrameError for a missing root (as frames::Dataset::scan()).
/// \throws std::runtime_error with whyNoFrames()'s message when nothing is selected.
frames::Dataset selectFrames(const std::string& root, const frames::DatasetFilter& filter,
                         const std::function<void(const std::string&)>& malformed = {});

}  // namespace kdes::eval
