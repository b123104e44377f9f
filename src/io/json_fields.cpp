#include "kdes/io/json_fields.h"

#include <stdexcept>

namespace kdes::io {
namespace {
// A value as it appears in an error: short enough for one line.
std::string shown(const nlohmann::json& x) {
  std::string s = x.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}
}  // namespace

JsonFields::JsonFields(nlohmann::json j, std::string what) : j_(std::move(j)), what_(std::move(what)) {
  if (!j_.is_object()) throw std::invalid_argument(what_ + ": expected a JSON object, got " + shown(j_));
}

const nlohmann::json& JsonFields::at(const std::string& key) {
  read_.insert(key);
  const auto it = j_.find(key);
  if (it == j_.end()) throw std::invalid_argument(what_ + ": missing key '" + key + "'");
  return *it;
}

void JsonFields::fail(const std::string& key, const nlohmann::json& x, const std::string& expected) const {
  throw std::invalid_argument(what_ + ": key '" + key + "': value " + shown(x) + " is not " + expected);
}

void JsonFields::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it)
    if (!read_.count(it.key()))
      throw std::invalid_argument(what_ + ": unknown key '" + it.key() +
                                  "' (written by another kdes version?)");
}

}  // namespace kdes::io
