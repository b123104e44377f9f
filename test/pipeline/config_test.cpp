// pipeline::configFromJson: strict config files (unknown keys, wrong types and numbers
// outside a field's range are errors naming the key; nothing is silently clamped).
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <string>

#include "kdes/pipeline/config.h"
#include "test_utils.h"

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

TEST(Config, EmptyWordRuleIsThePackagesByDefaultAndNamed) {
  using kdes::pooling::EmptyWordRule;
  EXPECT_EQ(PipelineConfig().codebook.empty_words, EmptyWordRule::KeepCentre);
  EXPECT_EQ(toJson(PipelineConfig())["codebook"]["empty_words"], "keep");
  EXPECT_EQ(configFromJson(json::parse(R"({"codebook":{"empty_words":"farthest"}})")).codebook.empty_words,
            EmptyWordRule::MoveToFarthest);
  EXPECT_NE(errorOf(R"({"codebook":{"empty_words":"nearest"}})").find("codebook.empty_words: unknown value"),
            std::string::npos);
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
  // Every element of a list field is checked too (fuzz_yaml_config found [.nan], i.e. a
  // NaN converted to int; 1e99 in JSON is the same undefined behaviour).
  for (const char* bad : {R"({"emk":{"spin":{"pyramid_levels":[1, 1e99]}}})", R"({"emk":{"spin":{"pyramid_levels":[2.5]}}})",
                          R"({"emk":{"spin":{"pyramid_levels":[true]}}})", R"({"emk":{"spin":{"pyramid_levels":3}}})"}) {
    const std::string e = errorOf(bad);
    EXPECT_NE(e.find("config: emk.spin.pyramid_levels: "), std::string::npos) << bad << " -> " << e;
  }
  EXPECT_EQ(errorOf(R"({"emk":{"spin":{"pyramid_levels":[1, 1e99]}}})"),
            "config: emk.spin.pyramid_levels: element 1e+99 is not an integer in [-2147483648, 2147483647]");
  {
    json j;
    j["emk"]["spin"]["pyramid_levels"] = {1, std::numeric_limits<double>::quiet_NaN()};
    EXPECT_THROW(configFromJson(j), std::invalid_argument);
  }
  EXPECT_EQ(configFromJson(json::parse(R"({"emk":{"spin":{"pyramid_levels":[1, 2]}}})")).emk.at(kdes::pipeline::DescriptorType::Spin).pyramid_levels,
            (std::vector<int>{1, 2}));
  // In-range extremes still parse.
  EXPECT_EQ(configFromJson(json::parse(R"({"codebook":{"words":2147483647}})")).codebook.words, 2147483647);
  EXPECT_EQ(configFromJson(json::parse(R"({"codebook":{"words":-2147483648}})")).codebook.words, -2147483647 - 1);
}

// A YAML config file (.yaml / .yml) is the same config as the JSON file it denotes: the
// same strict reader sees the same document, so the same errors name the same keys.
TEST(Config, YamlFilesAreTheSameConfigAsTheirJson) {
  kdes::test::TempDir tmp("config_yaml");
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string p = (tmp.path() / name).string();
    std::ofstream(p) << text;
    return p;
  };
  const std::string yaml =
      "# spin with smaller normals, fewer words\n"
      "seed: 303\n"
      "codebook:\n"
      "  words: 200\n"
      "  max_frames: 0\n"
      "spin:\n"
      "  radius: 0.04\n"
      "  normals: {half_window: 3, method: depth}\n"
      "emk:\n"
      "  spin:\n"
      "    strongest_per_word: false\n"
      "    pyramid_levels: [1, 2]\n"
      "covariance:\n"
      "  features: 'PDNKk'\n";
  const std::string json_text =
      R"({"seed":303,"codebook":{"words":200,"max_frames":0},"spin":{"radius":0.04,"normals":{"half_window":3,"method":"depth"}},)"
      R"("emk":{"spin":{"strongest_per_word":false,"pyramid_levels":[1,2]}},"covariance":{"features":"PDNKk"}})";
  const PipelineConfig from_yaml = kdes::pipeline::loadConfigFile(write("c.yaml", yaml));
  const PipelineConfig from_json = kdes::pipeline::loadConfigFile(write("c.json", json_text));
  EXPECT_EQ(toJson(from_yaml), toJson(from_json));
  EXPECT_EQ(from_yaml.codebook.words, 200);
  EXPECT_EQ(from_yaml.spin.normals.half_window, 3);
  EXPECT_EQ(toJson(kdes::pipeline::loadConfigFile(write("C.YML", yaml))), toJson(from_json));
  // An empty YAML file is the defaults.
  EXPECT_EQ(toJson(kdes::pipeline::loadConfigFile(write("empty.yaml", "# nothing\n"))), toJson(PipelineConfig()));

  auto errorOfFile = [&](const std::string& name, const std::string& text) -> std::string {
    try {
      kdes::pipeline::loadConfigFile(write(name, text));
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  // The strict reader's errors, now for YAML: unknown key, an integer field given 2.5 or a
  // quoted "200", a top level that is not a mapping; each names the file.
  const std::string p = (tmp.path() / "bad.yaml").string();
  EXPECT_EQ(errorOfFile("bad.yaml", "codebook:\n  wordz: 200\n"), p + ": config: unknown key codebook.wordz");
  EXPECT_NE(errorOfFile("bad.yaml", "codebook:\n  words: 2.5\n").find(p + ": config: codebook.words: value 2.5 is not an integer"),
            std::string::npos);
  EXPECT_NE(errorOfFile("bad.yaml", "codebook:\n  words: '200'\n").find("codebook.words"), std::string::npos);
  EXPECT_NE(errorOfFile("bad.yaml", "- 1\n- 2\n").find(p + ": config: the top level must be a JSON object"),
            std::string::npos);
  // YAML syntax errors name the file and the line.
  EXPECT_NE(errorOfFile("bad.yaml", "codebook:\n  words: [1, 2\n").find(p + ": not valid YAML:"), std::string::npos);
  EXPECT_NE(errorOfFile("bad.yaml", "a: 1\na: 2\n").find("key 'a' appears twice in one mapping (line 2)"),
            std::string::npos);
}

// object_only: off by default and then absent from the JSON (default stores and models keep
// their bytes); written when enabled, read back, a bad margin named.
TEST(Config, ObjectOnlyIsAbsentByDefaultAndRecordedWhenEnabled) {
  EXPECT_FALSE(PipelineConfig().object_only.enabled);
  EXPECT_FALSE(toJson(PipelineConfig()).contains("object_only"));
  const PipelineConfig c = configFromJson(json::parse(R"({"object_only":{"enabled":true,"margin":4}})"));
  EXPECT_TRUE(c.object_only.enabled);
  EXPECT_EQ(c.object_only.margin, 4);
  EXPECT_EQ(toJson(c)["object_only"], json::parse(R"({"enabled":true,"margin":4,"erosion":1})"));
  EXPECT_EQ(toJson(configFromJson(toJson(c))), toJson(c));
  EXPECT_EQ(configFromJson(json::parse(R"({"object_only":{"enabled":true}})")).object_only.margin, 8);
  EXPECT_NE(errorOf(R"({"object_only":{"margin":-1}})").find("object_only.margin"), std::string::npos);
  EXPECT_NE(errorOf(R"({"object_only":{"erosion":17}})").find("object_only.erosion"), std::string::npos);
  EXPECT_NE(errorOf(R"({"object_only":{"enable":true}})").find("object_only.enable"), std::string::npos);
}
