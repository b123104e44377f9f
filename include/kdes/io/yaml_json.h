#pragma once
// YAML configuration text as the JSON document it denotes, so a YAML config file goes
// through exactly the same strict reader as a JSON one (pipeline::configFromJson).
//
// Parsed with libyaml (a YAML 1.1 parser); values are resolved like YAML 1.2's core
// schema, which is what people who write configs by hand expect:
//   - a plain (unquoted) scalar is null for "", "~", null; a boolean for true/false (also
//     True/TRUE, False/FALSE; not yes/no/on/off); an integer for [-+]?[0-9]+; a number for
//     decimals and exponents ("0.1", "1e-6", ".5") and .inf/.nan (which the config then
//     rejects as not finite); a string otherwise;
//   - a quoted or block scalar ('...', "...", |, >) is always a string;
//   - mappings become objects (keys must be scalars, a repeated key is an error, order of
//     keys does not matter), sequences arrays.
// Not accepted (an error naming the line): several documents, anchors and aliases, tags
// other than the standard ones (!!str, !!int, !!float, !!bool, !!null, !!map, !!seq),
// nesting deeper than 64, and anything libyaml itself rejects (tabs for indentation,
// unclosed brackets, ...). Errors are std::runtime_error "<source>: not valid YAML: ...".
#include <nlohmann/json.hpp>
#include <string>

namespace kdes::io {

/// \brief The document of `text` as JSON, resolved as described above.
/// \param text the YAML text.
/// \param source (a file name) prefixes every error.
/// \return the JSON document.
/// \throws std::runtime_error "<source>: not valid YAML: ... (line N)" for anything not
/// accepted (see above).
/// \throws std::bad_alloc when libyaml cannot initialise its parser.
nlohmann::json parseYaml(const std::string& text, const std::string& source);

}  // namespace kdes::io
