#pragma once
// Strict reading of small JSON parameter objects: the `params` groups of model files
// (EMK, PCA, SVMs, scalers, the object classifier) and the values of config files.
//
// nlohmann's get<int>() of 2.5 truncates silently and of 1e99 is undefined behaviour (a
// float-to-int conversion out of range), and a key it does not know is simply ignored. A
// parameter read wrongly is a silent wrong answer at prediction time, so here:
//   - every number is kind- and range-checked before conversion: an integer field takes
//     a JSON integer within the type's range (2.5, 20.0, 1e99, 2^32 and -1 for an
//     unsigned field are errors), a floating field a finite number, a bool only
//     true/false, a string only a string;
//   - JsonFields::get() requires the key; JsonFields::finish() rejects any key no get()
//     asked for (a parameter written by a newer kdes must not be dropped).
// Errors are std::invalid_argument naming the object ("what") and the key; callers that
// read a file wrap them into an error naming the file (io::ModelFileError, config errors).
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

namespace kdes::io {

/// \brief True when `x` can be converted to T without truncation, overflow or a kind change.
/// \tparam T bool, an integral or a floating type.
/// \param x the JSON value.
/// \return for bool: a JSON boolean; integral: a JSON integer within T's range;
/// floating: a finite number within T's range.
template <class T>
bool jsonFits(const nlohmann::json& x) {
  if constexpr (std::is_same_v<T, bool>) {
    return x.is_boolean();
  } else if constexpr (std::is_integral_v<T>) {
    if (x.is_number_unsigned())
      return x.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    if (x.is_number_integer()) {
      const std::int64_t i = x.get<std::int64_t>();
      if constexpr (std::is_signed_v<T>)
        return i >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
               i <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
      else
        return i >= 0 && static_cast<std::uint64_t>(i) <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    }
    return false;
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!x.is_number()) return false;
    const double d = x.get<double>();
    return std::isfinite(d) && std::fabs(d) <= static_cast<double>(std::numeric_limits<T>::max());
  } else {
    static_assert(std::is_arithmetic_v<T>, "jsonFits is for arithmetic types");
    return false;
  }
}

/// \brief "true or false", "an integer in [a, b]", "a finite number": what jsonFits<T> accepts.
/// \return the phrase used in error messages.
template <class T>
std::string jsonKindName() {
  if constexpr (std::is_same_v<T, bool>)
    return "true or false";
  else if constexpr (std::is_integral_v<T>)
    return "an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
           std::to_string(std::numeric_limits<T>::max()) + "]";
  else
    return "a finite number";
}

/// \brief One JSON object read field by field: get() every key you know, then finish().
class JsonFields {
 public:
  /// \brief Starts reading the object `j`.
  /// \param j the object (copied).
  /// \param what names the object in every error.
  /// \throws std::invalid_argument("<what>: expected a JSON object, got ...") otherwise.
  JsonFields(nlohmann::json j, std::string what);

  /// \brief The required field `key` as T: bool, an integral or floating type, std::string,
  /// or std::vector of one of those (every element checked).
  /// \param key the field; marked as read.
  /// \return the converted value.
  /// \throws std::invalid_argument naming `what` and the key when the key is missing or
  /// the value is not of T's kind / range.
  template <class T>
  T get(const std::string& key) {
    return convert<T>(at(key), key);
  }
  /// \brief The required field `key` as it is (an object to read with another JsonFields, say).
  /// \return a reference into this object's copy; marks the key as read.
  /// \throws std::invalid_argument when the key is missing.
  const nlohmann::json& raw(const std::string& key) { return at(key); }
  /// \brief Whether the object has `key` (does not count as reading it).
  bool has(const std::string& key) const { return j_.contains(key); }

  /// \brief Ends reading: every key must have been read.
  /// \throws std::invalid_argument naming the first key that no get() asked for.
  void finish() const;

 private:
  const nlohmann::json& at(const std::string& key);
  [[noreturn]] void fail(const std::string& key, const nlohmann::json& x, const std::string& expected) const;

  template <class T>
  T convert(const nlohmann::json& x, const std::string& key) const {
    if constexpr (std::is_arithmetic_v<T>) {
      if (!jsonFits<T>(x)) fail(key, x, jsonKindName<T>());
      return x.get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!x.is_string()) fail(key, x, "a string");
      return x.get<std::string>();
    } else {
      using E = typename T::value_type;
      if (!x.is_array()) fail(key, x, "an array");
      T out;
      out.reserve(x.size());
      for (const auto& e : x) out.push_back(convert<E>(e, key + "[]"));
      return out;
    }
  }

  nlohmann::json j_;  ///< a copy: callers often pass a temporary (ModelArchive::getJson)
  std::string what_;
  std::set<std::string> read_;
};

}  // namespace kdes::io
