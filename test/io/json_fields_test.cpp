// io::JsonFields / io::jsonFits: strict reading of JSON parameter objects.
#include "kdes/io/json_fields.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <limits>

using kdes::io::JsonFields;
using kdes::io::jsonFits;
using nlohmann::json;

namespace {
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(JsonFits, IntegersTakeOnlyIntegersInRange) {
  EXPECT_TRUE(jsonFits<int>(json(7)));
  EXPECT_TRUE(jsonFits<int>(json(-7)));
  EXPECT_TRUE(jsonFits<int>(json(std::numeric_limits<int>::max())));
  EXPECT_TRUE(jsonFits<int>(json(std::numeric_limits<int>::min())));
  EXPECT_FALSE(jsonFits<int>(json(std::int64_t{std::numeric_limits<int>::max()} + 1)));
  EXPECT_FALSE(jsonFits<int>(json(std::int64_t{std::numeric_limits<int>::min()} - 1)));
  EXPECT_FALSE(jsonFits<int>(json(2.5)));
  EXPECT_FALSE(jsonFits<int>(json(20.0)));  // a float in the file is not an integer field
  EXPECT_FALSE(jsonFits<int>(json(1e99)));  // get<int>() of this is undefined behaviour
  EXPECT_FALSE(jsonFits<int>(json(true)));
  EXPECT_FALSE(jsonFits<int>(json("7")));
  EXPECT_FALSE(jsonFits<unsigned>(json(-1)));
  EXPECT_TRUE(jsonFits<unsigned>(json(std::numeric_limits<unsigned>::max())));
  EXPECT_FALSE(jsonFits<unsigned>(json(std::uint64_t{std::numeric_limits<unsigned>::max()} + 1)));
  EXPECT_TRUE(jsonFits<std::uint64_t>(json(std::numeric_limits<std::uint64_t>::max())));
  EXPECT_FALSE(jsonFits<std::int64_t>(json(std::numeric_limits<std::uint64_t>::max())));
}

TEST(JsonFits, FloatsTakeFiniteNumbersAndBoolsOnlyBooleans) {
  EXPECT_TRUE(jsonFits<double>(json(2.5)));
  EXPECT_TRUE(jsonFits<double>(json(3)));  // an integer is a valid number
  EXPECT_TRUE(jsonFits<double>(json(-1e300)));
  EXPECT_FALSE(jsonFits<float>(json(1e300)));  // beyond float's range
  EXPECT_FALSE(jsonFits<double>(json(std::numeric_limits<double>::infinity())));
  EXPECT_FALSE(jsonFits<double>(json("1.0")));
  EXPECT_FALSE(jsonFits<double>(json(nullptr)));
  EXPECT_TRUE(jsonFits<bool>(json(false)));
  EXPECT_FALSE(jsonFits<bool>(json(0)));
  EXPECT_FALSE(jsonFits<bool>(json("true")));
}

TEST(JsonFields, ReadsEveryKindAndRejectsMissingWrongAndUnknownKeys) {
  const json j = {{"gamma", 0.1}, {"levels", {1, 2, 3}}, {"mode", "l2"}, {"on", true}, {"n", 5}};
  JsonFields f(j, "EMK parameters");
  EXPECT_EQ(f.get<double>("gamma"), 0.1);
  EXPECT_EQ(f.get<std::vector<int>>("levels"), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(f.get<std::string>("mode"), "l2");
  EXPECT_TRUE(f.get<bool>("on"));
  EXPECT_TRUE(f.has("n"));
  // "n" not read yet: finish() names it.
  EXPECT_EQ(errorOf([&] { f.finish(); }), "EMK parameters: unknown key 'n' (written by another kdes version?)");
  EXPECT_EQ(f.get<int>("n"), 5);
  EXPECT_NO_THROW(f.finish());

  EXPECT_EQ(errorOf([&] { JsonFields(j, "p").get<int>("absent"); }), "p: missing key 'absent'");
  EXPECT_EQ(errorOf([&] { JsonFields(j, "p").get<int>("gamma"); }),
            "p: key 'gamma': value 0.1 is not an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(errorOf([&] { JsonFields(j, "p").get<std::string>("n"); }), "p: key 'n': value 5 is not a string");
  EXPECT_EQ(errorOf([&] { JsonFields(j, "p").get<std::vector<int>>("mode"); }),
            "p: key 'mode': value \"l2\" is not an array");
  const json bad_elem = {{"levels", {1, 2.5}}};
  EXPECT_EQ(errorOf([&] { JsonFields(bad_elem, "p").get<std::vector<int>>("levels"); }),
            "p: key 'levels[]': value 2.5 is not an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(errorOf([&] { JsonFields(json::array({1}), "p"); }), "p: expected a JSON object, got [1]");
}

TEST(JsonFields, KeepsItsOwnCopyOfATemporary) {
  // ModelArchive::getJson returns by value: the reader must not refer to a dead temporary.
  auto make = [] { return json{{"C", 10.0}, {"tag", std::string(200, 'x')}}; };
  JsonFields f(make(), "params");
  EXPECT_EQ(f.get<double>("C"), 10.0);
  EXPECT_EQ(f.get<std::string>("tag"), std::string(200, 'x'));
  EXPECT_NO_THROW(f.finish());
}
