#pragma once
// The frames a tool works on: a dataset folder scanned and filtered (frames::DatasetFilter),
// and, when that selects nothing, why, in the words of the tools' filter options
// ("no frame matches --instance apple_9").
#include <functional>
#include <string>

#include "kdes/frames/dataset.h"

namespace kdes::eval {

/// True when the filter restricts categories, instances or videos (not only --subsample).
bool restrictsFrames(const frames::DatasetFilter& filter);

/// What an empty selection of `scanned` means: each filter value that matches no frame
/// ("no frame matches --instance apple_9"), or the filters together, or a folder without
/// frames.
std::string whyNoFrames(const frames::Dataset& scanned, const frames::DatasetFilter& filter);

/// Scans `root` and applies `filter`; `malformed` (when given) sees each file whose name
/// does not parse, before the check. Throws frames::FrameError for a missing root and
/// std::runtime_error with whyNoFrames()'s message when nothing is selected.
frames::Dataset selectFrames(const std::string& root, const frames::DatasetFilter& filter,
                         const std::function<void(const std::string&)>& malformed = {});

}  // namespace kdes::eval
