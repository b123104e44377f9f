// pipeline::configFromJson: strict config files (unknown keys, wrong types and numbers
// outside a field's range are errors naming the key; nothing is silently clamped).
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "kdes/pipeline/config.h"

using kdes::pipeline::configFromJson;
using kdes::pipeline::PipelineConfig;
using kdes::pipeline::toJson;
using nlohmann::json;

namespace {
// The message of the std::invalid_argument that configFromJson(text) throws ("" if none).
std::string errorOf(const std::string& text) {
  try {
    configFromJson(json::parse(text));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, DefaultsRoundTripAndPartialFilesChangeOnlyTheirFields) {
  const json defaults = toJson(PipelineConfig());
  EXPECT_EQ(toJson(configFromJson(defaults)), defaults);
  const PipelineConfig c = configFromJson(json::parse(
      R"({"codebook":{"words":200,"seed":18446744073709551615},"kpca":{"radius":0.05},"spin":{"normals":{"method":"pcl"}}})"));
  EXPECT_EQ(c.codebook.words, 200);
  EXPECT_EQ(c.codebook.seed, 18446744073709551615ull);
  EXPECT_DOUBLE_EQ(c.kpca.radius, 0.05);
  EXPECT_EQ(c.spin.normals.method, "pcl");
  json expected = defaults;
  expected["codebook"]["words"] = 200;
  expected["codebook"]["seed"] = 18446744073709551615ull;
  expected["kpca"]["radius"] = 0.05;
  expected["spin"]["normals"]["method"] = "pcl";
  EXPECT_EQ(toJson(c), expected);
  // A float given for a double field and an integer for a double field are both numbers.
  EXPECT_DOUBLE_EQ(configFromJson(json::parse(R"({"power":1})")).power, 1.0);
}

TEST(Config, UnknownKeysAndValuesNameTheKey) {
  EXPECT_NE(errorOf(R"({"codebook":{"word":20}})").find("codebook.word"), std::string::npos);
  EXPECT_NE(errorOf(R"({"depth-gradient":{"normalization":"pepper"}})").find("depth-gradient.normalization"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"spin":{"radius":"5 cm"}})").find("spin.radius"), std::string::npos);
  EXPECT_NE(errorOf(R"({"spin":3})").find("spin must be an object"), std::string::npos);
  EXPECT_THROW(configFromJson(json::parse("[1, 2]")), std::invalid_argument);
}

// Found by test/fuzz/fuzz_config: nlohmann's get<int>() of a number outside int's range is
// a float-to-int overflow (undefined behaviour); such values are now errors.
TEST(Config, NumbersOutsideTheFieldsRangeOrKindAreErrors) {
  for (const char* bad : {R"({"codebook":{"max_frames":3088888888888888888888888888888888888888888888888}})",
                          R"({"codebook":{"words":1e99}})", R"({"codebook":{"words":4294967296}})",
                          R"({"codebook":{"words":-2147483649}})", R"({"codebook":{"words":2.5}})",
                          R"({"codebook":{"words":20.0}})", R"({"codebook":{"seed":-1}})",
                          R"({"codebook":{"seed":1.5}})", R"({"codebook":{"kmeans_plus_plus":1}})"}) {
    const std::string e = errorOf(bad);
    EXPECT_NE(e.find("codebook."), std::string::npos) << bad << " -> " << e;
    EXPECT_NE(e.find("is not"), std::string::npos) << bad << " -> " << e;
  }
  EXPECT_NE(errorOf(R"({"codebook":{"words":4294967296}})").find("an integer in [-2147483648, 2147483647]"),
            std::string::npos);
  // JSON text cannot hold an infinity (the parser rejects 1e400), but a json built in code can.
  for (double inf : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::quiet_NaN()}) {
    json j;
    j["kpca"]["gamma"] = inf;
    try {
      configFromJson(j);
      ADD_FAILURE() << inf;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("kpca.gamma"), std::string::npos);
      EXPECT_NE(std::string(e.what()).find("a finite number"), std::string::npos);
    }
  }
  // In-range extremes still parse.
  EXPECT_EQ(configFromJson(json::parse(R"({"codebook":{"words":2147483647}})")).codebook.words, 2147483647);
  EXPECT_EQ(configFromJson(json::parse(R"({"codebook":{"words":-2147483648}})")).codebook.words, -2147483647 - 1);
}
