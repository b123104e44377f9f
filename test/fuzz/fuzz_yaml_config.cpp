// libFuzzer: YAML configuration files (io::parseYaml, then pipeline::configFromJson, as
// loadConfigFile does for .yaml/.yml). Any input parses or throws a std::exception; a
// parsed config survives the round trip through toJson unchanged.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "kdes/io/yaml_json.h"
#include "kdes/pipeline/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  try {
    j = kdes::io::parseYaml(text, "fuzz.yaml");
  } catch (const std::runtime_error&) {
    return 0;
  }
  try {
    const kdes::pipeline::PipelineConfig c = kdes::pipeline::configFromJson(j.is_null() ? nlohmann::json::object() : j);
    const nlohmann::json back = kdes::pipeline::toJson(c);
    if (kdes::pipeline::toJson(kdes::pipeline::configFromJson(back)) != back) __builtin_trap();
  } catch (const std::exception&) {
  }
  return 0;
}
