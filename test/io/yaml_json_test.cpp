// io::parseYaml: YAML text as the JSON document it denotes (YAML 1.2 core-schema values).
#include "kdes/io/yaml_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

using kdes::io::parseYaml;
using nlohmann::json;

namespace {
json y(const std::string& text) { return parseYaml(text, "t.yaml"); }
std::string errorOf(const std::string& text) {
  try {
    parseYaml(text, "t.yaml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(YamlJson, PlainScalarsResolveLikeTheCoreSchema) {
  const json j = y(
      "i: 42\nneg: -7\nplus: +3\nbig: 18446744073709551615\nhuge: 123456789012345678901234567890\n"
      "f: 0.1\ne: 1e-6\nE: -2.5E+3\ndot: .5\ntrail: 5.\nt: true\nT: True\nF: FALSE\n"
      "n1: ~\nn2: null\nn3:\ns: hello world\nyes_is_text: yes\nver: 1.2.3\nhex: 0x1F\n"
      "inf: .inf\nninf: -.Inf\nnan: .NaN\ntiny: 1e-400\n");
  EXPECT_TRUE(j["i"].is_number_integer());
  EXPECT_EQ(j["i"], 42);
  EXPECT_EQ(j["neg"], -7);
  EXPECT_EQ(j["plus"], 3);
  EXPECT_TRUE(j["big"].is_number_unsigned());
  EXPECT_EQ(j["big"].get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_TRUE(j["huge"].is_number_float());
  EXPECT_DOUBLE_EQ(j["huge"].get<double>(), 1.2345678901234568e29);
  EXPECT_TRUE(j["f"].is_number_float());
  EXPECT_EQ(j["f"].get<double>(), 0.1);  // exactly the double nearest 0.1, as strtod/JSON give
  EXPECT_EQ(j["e"].get<double>(), 1e-6);
  EXPECT_EQ(j["E"].get<double>(), -2500.0);
  EXPECT_EQ(j["dot"].get<double>(), 0.5);
  EXPECT_EQ(j["trail"].get<double>(), 5.0);
  EXPECT_EQ(j["t"], true);
  EXPECT_EQ(j["T"], true);
  EXPECT_EQ(j["F"], false);
  EXPECT_TRUE(j["n1"].is_null());
  EXPECT_TRUE(j["n2"].is_null());
  EXPECT_TRUE(j["n3"].is_null());
  EXPECT_EQ(j["s"], "hello world");
  EXPECT_EQ(j["yes_is_text"], "yes");  // YAML 1.1's yes/no booleans are not taken
  EXPECT_EQ(j["ver"], "1.2.3");
  EXPECT_EQ(j["hex"], "0x1F");
  EXPECT_TRUE(std::isinf(j["inf"].get<double>()) && j["inf"].get<double>() > 0);
  EXPECT_TRUE(std::isinf(j["ninf"].get<double>()) && j["ninf"].get<double>() < 0);
  EXPECT_TRUE(std::isnan(j["nan"].get<double>()));
  EXPECT_EQ(j["tiny"].get<double>(), 0.0);
}

TEST(YamlJson, QuotedAndBlockScalarsAreStringsAndCollectionsNest) {
  const json j = y(
      "q1: '42'\nq2: \"true\"\nlit: |\n  two\n  lines\nlist: [1, 2.5, x]\n"
      "block:\n  - a\n  - {k: v, n: 1}\nflow: {a: {b: [true, ~]}}\n"
      "tagged: !!str 12\nfloat: !!float 3\n");
  EXPECT_EQ(j["q1"], "42");
  EXPECT_EQ(j["q2"], "true");
  EXPECT_EQ(j["lit"], "two\nlines\n");
  EXPECT_EQ(j["list"], json::parse(R"([1, 2.5, "x"])"));
  EXPECT_EQ(j["block"], json::parse(R"(["a", {"k": "v", "n": 1}])"));
  EXPECT_EQ(j["flow"], json::parse(R"({"a": {"b": [true, null]}})"));
  EXPECT_EQ(j["tagged"], "12");
  EXPECT_EQ(j["float"], 3);
  // The document as a whole: a JSON text is also YAML and gives the same document.
  const std::string text = R"({"codebook": {"words": 200, "seed": 3}, "levels": [1, 2, 3], "on": false})";
  EXPECT_EQ(y(text), json::parse(text));
  EXPECT_TRUE(y("").is_null());
  EXPECT_TRUE(y("# only a comment\n").is_null());
  EXPECT_EQ(y("--- \n- 1\n- 2\n...\n"), json::parse("[1, 2]"));
}

TEST(YamlJson, UnsupportedOrInvalidInputIsAnErrorNamingTheFileAndLine) {
  auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos;
  };
  std::string m = errorOf("a: 1\nb:\n  c: 2\n  c: 3\n");
  EXPECT_TRUE(has(m, "t.yaml: not valid YAML: key 'c' appears twice in one mapping (line 4)")) << m;
  m = errorOf("base: &b {x: 1}\nother: *b\n");
  EXPECT_TRUE(has(m, "anchors (&name) are not supported (line 1)")) << m;
  m = errorOf("a: 1\n---\nb: 2\n");
  EXPECT_TRUE(has(m, "more than one document (line 2)")) << m;
  m = errorOf("a: !custom 1\n");
  EXPECT_TRUE(has(m, "tag '!custom' is not supported")) << m;
  m = errorOf("a: !!int 2.5\n");
  EXPECT_TRUE(has(m, "'2.5' is not a valid !!int")) << m;
  m = errorOf("? [1, 2]\n: v\n");
  EXPECT_TRUE(has(m, "a mapping key must be a plain or quoted scalar")) << m;
  m = errorOf("a: [1, 2\n");
  EXPECT_TRUE(has(m, "t.yaml: not valid YAML:")) << m;
  EXPECT_TRUE(has(m, "(line ")) << m;
  m = errorOf("a:\n\tb: 1\n");  // a tab for indentation
  EXPECT_TRUE(has(m, "t.yaml: not valid YAML:")) << m;
  // Deep nesting is refused before it can exhaust anything.
  m = errorOf(std::string(100, '[') + std::string(100, ']'));
  EXPECT_TRUE(has(m, "nested deeper than 64 levels")) << m;
  EXPECT_EQ(y(std::string(64, '[') + std::string(64, ']')).is_array(), true);
  // Long scalars are fine (no recursive matching per character).
  const std::string digits(200000, '7');
  EXPECT_TRUE(y("n: " + digits + "\n")["n"].is_number_float());
}
