#include "kdes/io/yaml_json.h"

#include <yaml.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

namespace kdes::io {
namespace {

constexpr std::size_t kMaxDepth = 64;
const std::string kTagPrefix = "tag:yaml.org,2002:";

// libyaml's parser and event as RAII objects.
struct Parser {
  yaml_parser_t p;
  Parser() {
    if (!yaml_parser_initialize(&p)) throw std::bad_alloc();
  }
  ~Parser() { yaml_parser_delete(&p); }
};
struct Event {
  yaml_event_t e;
  bool live = false;
  ~Event() { reset(); }
  void reset() {
    if (live) yaml_event_delete(&e);
    live = false;
  }
};

bool isNull(const std::string& s) { return s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL"; }

// Hand-written matchers (std::regex recurses per character and can exhaust the stack on
// long input). digits(s, i): advances i over [0-9]*, returns how many.
std::size_t digits(const std::string& s, std::size_t& i) {
  const std::size_t b = i;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
  return i - b;
}
// [-+]?[0-9]+
bool isInteger(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  return digits(s, i) > 0 && i == s.size();
}
// [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?
bool isDecimal(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  const std::size_t whole = digits(s, i);
  std::size_t frac = 0;
  if (i < s.size() && s[i] == '.') {
    ++i;
    frac = digits(s, i);
  }
  if (whole == 0 && frac == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    if (digits(s, i) == 0) return false;
  }
  return i == s.size();
}

// A decimal of isInteger/isDecimal's form as a double (std::from_chars: independent of the
// C locale, unlike strtod; a leading '+' skipped, as from_chars does not take it).
double toDouble(const std::string& s) {
  const char* b = s.data() + (s[0] == '+' ? 1 : 0);
  double d = 0;
  const auto r = std::from_chars(b, s.data() + s.size(), d);
  if (r.ec == std::errc::result_out_of_range) {
    // Underflow (a negative exponent) is +-0; overflow +-inf, which the readers then reject
    // as not finite.
    const std::size_t e = s.find_first_of("eE");
    const bool tiny = e != std::string::npos && e + 1 < s.size() && s[e + 1] == '-';
    const double m = tiny ? 0.0 : std::numeric_limits<double>::infinity();
    return s[0] == '-' ? -m : m;
  }
  return d;
}

// A plain scalar, resolved like YAML 1.2's core schema (see the header).
nlohmann::json resolvePlain(const std::string& s) {
  if (isNull(s)) return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  if (isInteger(s)) {
    const char* b = s.data() + (s[0] == '+' ? 1 : 0);
    const char* e = s.data() + s.size();
    std::int64_t i = 0;
    if (auto r = std::from_chars(b, e, i); r.ec == std::errc() && r.ptr == e) return i;
    std::uint64_t u = 0;
    if (auto r = std::from_chars(b, e, u); r.ec == std::errc() && r.ptr == e) return u;
    return toDouble(s);  // beyond 64 bits: a (large) number, like JSON
  }
  if (isDecimal(s)) return toDouble(s);
  const std::string t = s[0] == '-' || s[0] == '+' ? s.substr(1) : s;
  if (t == ".inf" || t == ".Inf" || t == ".INF")
    return s[0] == '-' ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  return s;
}

// One open mapping or sequence.
struct Frame {
  nlohmann::json value;
  bool is_map = false;
  bool have_key = false;  // mapping: the next scalar is a value, not a key
  std::string key;
};

}  // namespace

nlohmann::json parseYaml(const std::string& text, const std::string& source) {
  Parser parser;
  yaml_parser_set_input_string(&parser.p, reinterpret_cast<const unsigned char*>(text.data()), text.size());
  auto fail = [&](std::size_t line, const std::string& what) -> void {
    throw std::runtime_error(source + ": not valid YAML: " + what + " (line " + std::to_string(line + 1) + ")");
  };
  std::vector<Frame> stack;
  nlohmann::json document;  // null until a value is added: an empty stream is null
  int documents = 0;
  // Adds a finished value to the innermost open collection (or makes it the document).
  auto add = [&](nlohmann::json v, std::size_t line) {
    if (stack.empty()) {
      document = std::move(v);
      return;
    }
    Frame& f = stack.back();
    if (!f.is_map) {
      f.value.push_back(std::move(v));
    } else if (!f.have_key) {
      fail(line, "a mapping key must be a plain or quoted scalar");
    } else {
      f.value[f.key] = std::move(v);
      f.have_key = false;
    }
  };
  Event ev;
  for (;;) {
    ev.reset();
    if (!yaml_parser_parse(&parser.p, &ev.e)) {
      const std::string problem = parser.p.problem ? parser.p.problem : "parse error";
      const std::string context = parser.p.context ? std::string(parser.p.context) + ": " : "";
      fail(parser.p.problem_mark.line, context + problem);
    }
    ev.live = true;
    const yaml_event_t& e = ev.e;
    const std::size_t line = e.start_mark.line;
    auto checkTag = [&](const yaml_char_t* tag, const char* allowed) {
      if (!tag) return;
      const std::string t(reinterpret_cast<const char*>(tag));
      if (t.rfind(kTagPrefix, 0) != 0) fail(line, "tag '" + t + "' is not supported");
      const std::string name = t.substr(kTagPrefix.size());
      if (std::string(allowed).find("," + name + ",") == std::string::npos)
        fail(line, "tag '!!" + name + "' is not supported here");
    };
    switch (e.type) {
      case YAML_STREAM_START_EVENT:
      case YAML_DOCUMENT_END_EVENT:
        break;
      case YAML_DOCUMENT_START_EVENT:
        if (++documents > 1) fail(line, "more than one document");
        break;
      case YAML_STREAM_END_EVENT:
        return document;
      case YAML_ALIAS_EVENT:
        fail(line, "aliases (*name) are not supported");
        break;
      case YAML_SCALAR_EVENT: {
        if (e.data.scalar.anchor) fail(line, "anchors (&name) are not supported");
        checkTag(e.data.scalar.tag, ",str,int,float,bool,null,");
        const std::string s(reinterpret_cast<const char*>(e.data.scalar.value), e.data.scalar.length);
        const bool plain = e.data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
        if (!stack.empty() && stack.back().is_map && !stack.back().have_key) {
          Frame& f = stack.back();
          if (f.value.contains(s)) fail(line, "key '" + s + "' appears twice in one mapping");
          f.key = s;
          f.have_key = true;
          break;
        }
        nlohmann::json v = plain ? resolvePlain(s) : nlohmann::json(s);
        if (e.data.scalar.tag) {
          const std::string name =
              std::string(reinterpret_cast<const char*>(e.data.scalar.tag)).substr(kTagPrefix.size());
          if (name == "str") v = s;
          else if ((name == "int" && !v.is_number_integer()) || (name == "float" && !v.is_number()) ||
                   (name == "bool" && !v.is_boolean()) || (name == "null" && !v.is_null()))
            fail(line, "'" + s + "' is not a valid !!" + name);
        }
        add(std::move(v), line);
        break;
      }
      case YAML_SEQUENCE_START_EVENT:
      case YAML_MAPPING_START_EVENT: {
        const bool is_map = e.type == YAML_MAPPING_START_EVENT;
        const yaml_char_t* anchor = is_map ? e.data.mapping_start.anchor : e.data.sequence_start.anchor;
        if (anchor) fail(line, "anchors (&name) are not supported");
        checkTag(is_map ? e.data.mapping_start.tag : e.data.sequence_start.tag, is_map ? ",map," : ",seq,");
        if (!stack.empty() && stack.back().is_map && !stack.back().have_key)
          fail(line, "a mapping key must be a plain or quoted scalar");
        if (stack.size() >= kMaxDepth) fail(line, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
        Frame f;
        f.is_map = is_map;
        f.value = is_map ? nlohmann::json::object() : nlohmann::json::array();
        stack.push_back(std::move(f));
        break;
      }
      case YAML_SEQUENCE_END_EVENT:
      case YAML_MAPPING_END_EVENT: {
        nlohmann::json v = std::move(stack.back().value);
        stack.pop_back();
        add(std::move(v), line);
        break;
      }
      case YAML_NO_EVENT:
        fail(line, "unexpected end of input");
        break;
    }
  }
}

}  // namespace kdes::io
