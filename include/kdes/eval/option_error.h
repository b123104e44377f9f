#pragma once
// The error of a malformed option value in the calls behind the tools (store_training.h,
// batch_prediction.h): the tools exit 1 (usage) on it and 2 (input) on their other errors.
#include <stdexcept>

namespace kdes::eval {

/// \brief A malformed option value (the tools exit 1, usage, on it).
class OptionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace kdes::eval
