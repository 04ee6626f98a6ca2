// io/config.cpp — TOML validation against a Schema (see config.hpp for the promise).
//
// toml++ parses (and reports syntax errors, duplicate keys, bad numbers with their
// line/column); this file walks the parsed tree against the Schema, collecting every
// problem before throwing one ConfigError. Included files are parsed into their own
// documents that stay alive during validation, so every node keeps its own source file
// and position for messages and origins.
#include "arenite/io/config.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>
#include <tuple>
#include <variant>

#include "arenite/io/input_file.hpp"

namespace arenite::io {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// Small text helpers

namespace {

constexpr int kMaxIncludeDepth = 8;
constexpr std::uintmax_t kMaxIncludeBytes = std::uintmax_t{16} << 20;

std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += sep;
    out += items[i];
  }
  return out;
}

std::string_view trim(std::string_view s) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

struct Utf8Char {
  char32_t code = 0;
  std::size_t length = 1;  ///< bytes used (1 for an invalid byte)
  bool valid = false;
};

/// Decodes one UTF-8 sequence at s[i] (RFC 3629: no overlong forms, surrogates or code
/// points beyond U+10FFFF).
Utf8Char decode_utf8(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t at) -> unsigned {
    return at < s.size() ? static_cast<unsigned char>(s[at]) : 0u;
  };
  const auto in = [](unsigned b, unsigned lo, unsigned hi) { return b >= lo && b <= hi; };
  const unsigned c = byte(i);
  if (c <= 0x7F) return {c, 1, true};
  unsigned len = 0;
  unsigned lo = 0x80;
  unsigned hi = 0xBF;
  if (in(c, 0xC2, 0xDF)) {
    len = 2;
  } else if (c == 0xE0) {
    len = 3;
    lo = 0xA0;
  } else if (c == 0xED) {
    len = 3;
    hi = 0x9F;
  } else if (in(c, 0xE1, 0xEF)) {
    len = 3;
  } else if (c == 0xF0) {
    len = 4;
    lo = 0x90;
  } else if (in(c, 0xF1, 0xF3)) {
    len = 4;
  } else if (c == 0xF4) {
    len = 4;
    hi = 0x8F;
  } else {
    return {c, 1, false};
  }
  if (!in(byte(i + 1), lo, hi)) return {c, 1, false};
  for (unsigned k = 2; k < len; ++k)
    if (!in(byte(i + k), 0x80, 0xBF)) return {c, 1, false};
  char32_t code = c & (len == 2 ? 0x1Fu : len == 3 ? 0x0Fu : 0x07u);
  for (unsigned k = 1; k < len; ++k) code = (code << 6) | (byte(i + k) & 0x3Fu);
  return {code, len, true};
}

bool valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const Utf8Char ch = decode_utf8(s, i);
    if (!ch.valid) return false;
    i += ch.length;
  }
  return true;
}

/// The outcome of preparing a TOML text for toml++.
struct Screened {
  bool ok = true;
  int line = 0;  ///< of the offending character when !ok
  int column = 0;
  std::string message;
  std::string ascii;  ///< the text in pure ASCII with the same meaning (see screen_toml)
  std::vector<std::vector<int>> columns;  ///< columns[line-1][ascii column-1] = text column
};

/// Prepares a TOML text for toml++ 3.3, which reaches __builtin_unreachable (undefined
/// behaviour) when it asks whether certain non-ASCII code points are whitespace
/// (marzer/tomlplusplus issues #190 and #295, fixed upstream by pull request #305).
///  - Raw control characters, invalid UTF-8 and non-ASCII characters outside strings and
///    comments are refused here, as the syntax errors they are.
///  - `ascii` is the same document in pure ASCII: non-ASCII characters in strings become
///    \uXXXX escapes (literal strings are turned into the equivalent basic strings), those
///    in comments become '?'; a backslash before a non-ASCII character is refused (it is
///    no escape). toml++ parses only this form, so it never sees a non-ASCII character.
Screened screen_toml(std::string_view text) {
  enum class State { Normal, Comment, Basic, Literal, MultiBasic, MultiLiteral };
  Screened out;
  std::string& ascii = out.ascii;
  ascii.reserve(text.size() + 16);
  State st = State::Normal;
  char last = '\n';  ///< last non-blank character outside strings and comments
  int line = 1;
  int column = 1;  ///< of text[i], in code points
  out.columns.emplace_back();
  const auto starts = [&](std::size_t at, std::string_view w) {
    return text.substr(std::min(at, text.size()), w.size()) == w;
  };
  const auto printable_ascii_at = [&](std::size_t at) {
    return at < text.size() && text[at] >= 0x20 && text[at] < 0x7F;
  };
  /// Appends ASCII text that stands for the character at `column`.
  const auto emit = [&](std::string_view s) {
    ascii += s;
    for (std::size_t k = 0; k < s.size(); ++k) out.columns.back().push_back(column);
  };
  const auto fail = [&](std::string message) {
    out.ok = false;
    out.line = line;
    out.column = column;
    out.message = std::move(message);
    return out;
  };
  const auto escape = [](char32_t code) {
    const auto c = static_cast<std::uint32_t>(code);
    return c > 0xFFFF ? fmt::format("\\U{:08X}", c) : fmt::format("\\u{:04X}", c);
  };
  std::size_t i = 0;
  if (starts(0, "\xEF\xBB\xBF")) i = 3;  // toml++ accepts a byte-order mark; dropped here
  while (i < text.size()) {
    const char c = text[i];
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      emit("\n");
      ++line;
      column = 1;
      out.columns.emplace_back();
      if (st == State::Comment || st == State::Basic || st == State::Literal) st = State::Normal;
      if (st == State::Normal) last = '\n';
      ++i;
      continue;
    }
    // TOML allows no raw control character but tab (and CR before LF), in strings and
    // comments too, and the text must be UTF-8.
    if ((u < 0x20 && c != '\t' && !(c == '\r' && starts(i, "\r\n"))) || u == 0x7F)
      return fail(
          fmt::format("control character U+{:04X} is not allowed (inside a string "
                      "write it as an escape)",
                      static_cast<unsigned>(u)));
    if (u >= 0x80) {
      const Utf8Char ch = decode_utf8(text, i);
      if (!ch.valid)
        return fail(fmt::format("invalid UTF-8 byte 0x{:02X}", static_cast<unsigned>(u)));
      if (st == State::Normal)
        return fail(
            fmt::format("character '{}' (U+{:04X}) is not allowed outside a string or "
                        "comment",
                        text.substr(i, ch.length), static_cast<std::uint32_t>(ch.code)));
      emit(st == State::Comment ? std::string("?") : escape(ch.code));
      i += ch.length;
      ++column;
      continue;
    }
    std::size_t used = 1;  // bytes of text consumed by this step
    switch (st) {
      case State::Normal:
        // A quote opens a string only where TOML allows one (after a line start, '=', '[',
        // ',', '{' or '.'); elsewhere, as in "0'''x", it is part of a bad bare value.
        if (c == '#') {
          st = State::Comment;
          emit("#");
        } else if ((c == '"' || c == '\'') &&
                   std::string_view("\n=[,{.").find(last) != std::string_view::npos) {
          const bool multi = starts(i, c == '"' ? "\"\"\"" : "'''");
          st = c == '"' ? (multi ? State::MultiBasic : State::Basic)
                        : (multi ? State::MultiLiteral : State::Literal);
          used = multi ? 3 : 1;
          emit(multi ? "\"\"\"" : "\"");
        } else {
          emit(std::string_view(&text[i], 1));
        }
        if (c != ' ' && c != '\t') last = c;
        break;
      case State::Comment:
        emit(std::string_view(&text[i], 1));
        break;
      case State::Basic:
        if (c == '\\' && !printable_ascii_at(i + 1)) {
          // a backslash before a non-ASCII or control character is no TOML escape (the
          // ASCII form would otherwise turn it into a valid "\\" + \uXXXX)
          return fail(
              "invalid escape sequence: a backslash in a string must be followed by "
              "one of b t n f r e \" \\ u U");
        }
        if (c == '\\') {
          emit(text.substr(i, 2));  // an escape: the escaped character cannot end the string
          used = 2;
        } else {
          if (c == '"') {
            st = State::Normal;
            last = c;
          }
          emit(std::string_view(&text[i], 1));
        }
        break;
      case State::Literal:
        if (c == '\'') {
          st = State::Normal;
          last = c;
          emit("\"");
        } else {
          emit(c == '\\' ? "\\\\" : c == '"' ? "\\\"" : std::string_view(&text[i], 1));
        }
        break;
      case State::MultiBasic:
        if (starts(i, "\"\"\"")) {
          used = 3;
          while (i + used < text.size() && text[i + used] == '"') ++used;  // content quotes
          emit(text.substr(i, used));
          st = State::Normal;
          last = '"';
        } else if (c == '\\') {
          std::size_t j = i + 1;
          while (j < text.size() && (text[j] == ' ' || text[j] == '\t')) ++j;
          if (j < text.size() && (text[j] == '\n' || starts(j, "\r\n"))) {
            // A line-ending backslash trims whitespace and newlines up to the next character
            // (a non-ASCII one is escaped like any other by the next iteration).
            emit("\\");
            ++i;
            ++column;
            while (i < text.size() &&
                   (text[i] == ' ' || text[i] == '\t' || text[i] == '\n' || text[i] == '\r')) {
              emit(std::string_view(&text[i], 1));
              if (text[i] == '\n') {
                ++line;
                column = 1;
                out.columns.emplace_back();
              } else {
                ++column;
              }
              ++i;
            }
            continue;
          }
          if (!printable_ascii_at(i + 1)) {
            return fail(
                "invalid escape sequence: a backslash in a string must be followed by "
                "one of b t n f r e \" \\ u U, or end the line");
          }
          used = 2;  // an ordinary escape
          emit(text.substr(i, used));
        } else {
          emit(std::string_view(&text[i], 1));
        }
        break;
      case State::MultiLiteral:
        if (starts(i, "'''")) {
          used = 3;
          while (i + used < text.size() && text[i + used] == '\'') ++used;
          emit(std::string(used - 3, '\''));  // quotes of content, then the closing delimiter
          emit("\"\"\"");
          st = State::Normal;
          last = '\'';
        } else {
          emit(c == '\\' ? "\\\\" : c == '"' ? "\\\"" : std::string_view(&text[i], 1));
        }
        break;
    }
    i += used;
    column += static_cast<int>(used);
  }
  return out;
}

struct TomlSyntaxError {
  int line = 0;
  int column = 0;
  std::string message;
};

/// A parsed document and, per line, the text column of each column of its ASCII form.
struct ParsedToml {
  toml::table table;
  std::vector<std::vector<int>> columns;
};

/// The column in the text of (line, column) of the ASCII form.
int text_column(const std::vector<std::vector<int>>& columns, int line, int column) {
  if (line >= 1 && static_cast<std::size_t>(line) <= columns.size()) {
    const auto& map = columns[static_cast<std::size_t>(line - 1)];
    if (column >= 1 && static_cast<std::size_t>(column) <= map.size())
      return map[static_cast<std::size_t>(column - 1)];
  }
  return column;
}

/// Parses a TOML text with toml++ without ever exposing it to the undefined behaviour
/// described at screen_toml: only the ASCII form is parsed, and positions (of nodes and of
/// syntax errors) are mapped back to the columns of the text.
std::variant<ParsedToml, TomlSyntaxError> parse_toml(std::string_view text,
                                                     const std::string& name) {
  Screened s = screen_toml(text);
  if (!s.ok) return TomlSyntaxError{s.line, s.column, s.message};
  // toml++ 3.3 never sees the text itself when it holds non-ASCII characters (a second,
  // position-exact parse of it reached the undefined behaviour: fuzz finding, regression
  // seed regress-nonascii-string-in-array.toml); positions are mapped back instead.
  try {
    return ParsedToml{toml::parse(std::string_view(s.ascii), std::string_view(name)),
                      std::move(s.columns)};
  } catch (const toml::parse_error& e) {
    const int line = static_cast<int>(e.source().begin.line);
    const int column = text_column(s.columns, line, static_cast<int>(e.source().begin.column));
    return TomlSyntaxError{line, column, std::string(e.description())};
  }
}

std::string format_number(double v) {
  return fmt::format("{}", v);
}

std::string type_name(ValueType t) {
  switch (t) {
    case ValueType::Float:
      return "float";
    case ValueType::Integer:
      return "integer";
    case ValueType::Boolean:
      return "boolean";
    case ValueType::String:
      return "string";
    case ValueType::FloatArray:
      return "array of floats";
    case ValueType::StringArray:
      return "array of strings";
  }
  return "value";
}

std::string expected_phrase(ValueType t) {
  switch (t) {
    case ValueType::Float:
      return "expected a float (an integer is accepted)";
    case ValueType::Integer:
      return "expected an integer";
    case ValueType::Boolean:
      return "expected a boolean (true or false)";
    case ValueType::String:
      return "expected a string";
    case ValueType::FloatArray:
      return "expected an array of floats";
    case ValueType::StringArray:
      return "expected an array of strings";
  }
  return "unexpected value";
}

std::string shorten(std::string_view s, std::size_t n = 40) {
  if (s.size() <= n) return std::string(s);
  return std::string(s.substr(0, n)) + "...";
}

/// "string \"abc\"", "integer 5", "table", ... for messages.
std::string describe_node(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return fmt::format("string \"{}\"", shorten(n.as_string()->get()));
    case toml::node_type::integer:
      return fmt::format("integer {}", n.as_integer()->get());
    case toml::node_type::floating_point:
      return fmt::format("float {}", n.as_floating_point()->get());
    case toml::node_type::boolean:
      return n.as_boolean()->get() ? "boolean true" : "boolean false";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

const KeySpec* find_key(const SectionSpec& s, std::string_view key) {
  for (const auto& k : s.keys)
    if (k.name == key) return &k;
  return nullptr;
}

std::vector<std::string> key_names(const SectionSpec& s) {
  std::vector<std::string> names;
  for (const auto& k : s.keys) names.push_back(k.name);
  return names;
}

std::vector<std::string> split_dots(std::string_view name) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = name.find('.', start);
    parts.emplace_back(name.substr(start, dot == std::string_view::npos ? name.npos : dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return parts;
}

bool is_bare_key(std::string_view k) {
  if (k.empty()) return false;
  return std::all_of(k.begin(), k.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

/// A TOML basic string. toml++'s default printing may choose a multi-line literal string,
/// which breaks for text that itself contains ''' (found by fuzz_toml_config), so only
/// single-line basic strings with escapes are allowed here.
std::string toml_string_literal(const std::string& s) {
  std::ostringstream os;
  os << toml::toml_formatter{toml::value<std::string>(s),
                             toml::format_flags::allow_unicode_strings};
  return os.str();
}

std::string toml_key(std::string_view k) {
  return is_bare_key(k) ? std::string(k) : toml_string_literal(std::string(k));
}

std::string toml_table_name(std::string_view dotted) {
  std::vector<std::string> parts;
  for (const auto& p : split_dots(dotted)) parts.push_back(toml_key(p));
  return join(parts, ".");
}

std::string toml_float(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a TOML float
  return s;
}

std::string toml_value_text(const ConfigValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate>) {
          return "";
        } else if constexpr (std::is_same_v<T, double>) {
          return toml_float(x);
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          return fmt::format("{}", x);
        } else if constexpr (std::is_same_v<T, bool>) {
          return x ? "true" : "false";
        } else if constexpr (std::is_same_v<T, std::string>) {
          return toml_string_literal(x);
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          std::vector<std::string> items;
          for (double d : x) items.push_back(toml_float(d));
          return "[" + join(items, ", ") + "]";
        } else {
          std::vector<std::string> items;
          for (const auto& s : x) items.push_back(toml_string_literal(s));
          return "[" + join(items, ", ") + "]";
        }
      },
      v);
}

nlohmann::json to_json_value(const ConfigValue& v) {
  return std::visit(
      [](const auto& x) -> nlohmann::json {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate>) {
          return nullptr;
        } else {
          return nlohmann::json(x);
        }
      },
      v);
}

std::string value_type_name(const ConfigValue& v) {
  static const char* const names[] = {"nothing", "float",           "integer",         "boolean",
                                      "string",  "array of floats", "array of strings"};
  return names[v.index()];
}

/// A default given as an integer for a Float key is widened, so get_float works.
ConfigValue normalised_default(const KeySpec& spec) {
  if (spec.type == ValueType::Float)
    if (const auto* i = std::get_if<std::int64_t>(&spec.default_value))
      return static_cast<double>(*i);
  return spec.default_value;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Schema, issues, errors

Schema& Schema::add(const Schema& other) {
  for (const auto& s : other.sections) {
    auto it = std::find_if(sections.begin(), sections.end(),
                           [&](const SectionSpec& x) { return x.name == s.name; });
    if (it == sections.end()) {
      sections.push_back(s);
      continue;
    }
    for (const auto& k : s.keys) {
      const KeySpec* existing = find_key(*it, k.name);
      if (!existing) {
        it->keys.push_back(k);
      } else if (existing->type != k.type) {
        throw std::invalid_argument(fmt::format(
            "Schema::add: key {}.{} defined twice with different types", s.name, k.name));
      }
    }
    it->required = it->required || s.required;
    it->includable = it->includable || s.includable;
    if (it->repeated != s.repeated)
      throw std::invalid_argument(
          fmt::format("Schema::add: section [{}] defined both repeated and not", s.name));
  }
  return *this;
}

const SectionSpec* Schema::find_section(std::string_view name) const {
  for (const auto& s : sections)
    if (s.name == name) return &s;
  return nullptr;
}

std::string ConfigIssue::to_string() const {
  if (file == "--set") return fmt::format("--set {}: {}", key_path, message);
  std::string out = file;
  if (line > 0) out += fmt::format(":{}:{}", line, column);
  out += ": ";
  if (!key_path.empty()) out += key_path + ": ";
  return out + message;
}

namespace {
std::string join_issues(const std::vector<ConfigIssue>& issues) {
  std::vector<std::string> lines;
  for (const auto& i : issues) lines.push_back(i.to_string());
  return join(lines, "\n");
}
}  // namespace

ConfigError::ConfigError(std::vector<ConfigIssue> issues)
    : InputError(join_issues(issues)), issues_(std::move(issues)) {}

// ---------------------------------------------------------------------------------------
// did_you_mean, describe_allowed, markdown

namespace {
/// Edit distance with adjacent transpositions (optimal string alignment), ignoring case:
/// "grian" is two edits from "grains", as a typist would count it.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const auto lower = [](char c) {
    return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  };
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> d((n + 1) * (m + 1));
  const auto at = [&](std::size_t i, std::size_t j) -> std::size_t& { return d[i * (m + 1) + j]; };
  for (std::size_t i = 0; i <= n; ++i) at(i, 0) = i;
  for (std::size_t j = 0; j <= m; ++j) at(0, j) = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      at(i, j) = std::min({at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
          lower(a[i - 2]) == lower(b[j - 1]))
        at(i, j) = std::min(at(i, j), at(i - 2, j - 2) + 1);
    }
  }
  return at(n, m);
}
}  // namespace

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  if (word.empty() || candidates.empty()) return {};
  // Typos: edit distance scaled with the word length.
  const std::size_t limit = word.size() <= 2 ? 0 : word.size() <= 4 ? 1 : word.size() <= 8 ? 2 : 3;
  std::string best;
  std::size_t best_d = limit + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  if (!best.empty()) return best;
  // Missing or extra unit suffix: "porosity" for "porosity_fraction" and vice versa.
  for (const auto& c : candidates) {
    const std::string_view shorter = c.size() < word.size() ? std::string_view(c) : word;
    const std::string_view longer = c.size() < word.size() ? word : std::string_view(c);
    if (shorter.size() >= 4 && longer.substr(0, shorter.size()) == shorter) return c;
  }
  return {};
}

KeySpec float_key(std::string name, std::optional<double> default_value, std::optional<double> min,
                  bool min_exclusive, std::optional<double> max, bool max_exclusive,
                  std::string description, bool required) {
  KeySpec k;
  k.name = std::move(name);
  k.type = ValueType::Float;
  if (default_value) k.default_value = *default_value;
  k.required = required;
  k.min = min;
  k.min_exclusive = min_exclusive;
  k.max = max;
  k.max_exclusive = max_exclusive;
  k.description = std::move(description);
  return k;
}

KeySpec integer_key(std::string name, std::int64_t default_value, double min, double max,
                    std::string description) {
  KeySpec k;
  k.name = std::move(name);
  k.type = ValueType::Integer;
  k.default_value = default_value;
  k.min = min;
  k.max = max;
  k.description = std::move(description);
  return k;
}

KeySpec string_key(std::string name, std::optional<std::string> default_value,
                   std::vector<std::string> allowed, std::string description, bool required) {
  KeySpec k;
  k.name = std::move(name);
  k.type = ValueType::String;
  if (default_value) k.default_value = std::move(*default_value);
  k.required = required;
  k.allowed = std::move(allowed);
  k.description = std::move(description);
  return k;
}

KeySpec bool_key(std::string name, bool default_value, std::string description) {
  KeySpec k;
  k.name = std::move(name);
  k.type = ValueType::Boolean;
  k.default_value = default_value;
  k.description = std::move(description);
  return k;
}

std::string describe_allowed(const KeySpec& spec) {
  if (!spec.allowed.empty()) return "one of: " + join(spec.allowed, ", ");
  const bool numeric = spec.type == ValueType::Float || spec.type == ValueType::Integer ||
                       spec.type == ValueType::FloatArray;
  std::string range;
  if (numeric && (spec.min || spec.max)) {
    const std::string lo_op = spec.min_exclusive ? "<" : "<=";
    const std::string hi_op = spec.max_exclusive ? "<" : "<=";
    if (spec.min && spec.max)
      range = fmt::format("{} {} value {} {}", format_number(*spec.min), lo_op, hi_op,
                          format_number(*spec.max));
    else if (spec.min)
      range = fmt::format("value {} {}", spec.min_exclusive ? ">" : ">=", format_number(*spec.min));
    else
      range = fmt::format("value {} {}", hi_op, format_number(*spec.max));
  }
  switch (spec.type) {
    case ValueType::Float:
      return range.empty() ? "any finite float" : range;
    case ValueType::Integer:
      return range.empty() ? "any integer" : "integer, " + range;
    case ValueType::Boolean:
      return "true or false";
    case ValueType::String:
      return "any string";
    case ValueType::FloatArray:
      return range.empty() ? "array of finite floats" : "array of floats, each " + range;
    case ValueType::StringArray:
      return "array of strings";
  }
  return {};
}

std::string schema_to_markdown(const Schema& schema) {
  const auto cell = [](std::string s) {
    std::string out;
    for (char c : s) {
      if (c == '|')
        out += "\\|";
      else if (c == '\n')
        out += ' ';
      else
        out += c;
    }
    return out;
  };
  std::string md;
  for (const auto& s : schema.sections) {
    std::vector<std::string> flags;
    flags.push_back(s.required ? "required" : "optional");
    if (s.repeated) flags.push_back(fmt::format("repeated: one [[{}]] table per entry", s.name));
    if (s.includable)
      flags.push_back(
          fmt::format("includable: `file = \"other.toml\"` reads that file's [{}] first", s.name));
    md += fmt::format("### {}{}{}\n\n", s.repeated ? "[[" : "[", s.name, s.repeated ? "]]" : "]");
    md += fmt::format("*{}*\n\n", join(flags, "; "));
    if (!s.description.empty()) md += cell(s.description) + "\n\n";
    md += "| key | type | required | default | allowed | description |\n";
    md += "|---|---|---|---|---|---|\n";
    for (const auto& k : s.keys) {
      const ConfigValue def = normalised_default(k);
      const std::string def_text = std::holds_alternative<std::monostate>(def)
                                       ? "—"
                                       : fmt::format("`{}`", toml_value_text(def));
      md += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.name, type_name(k.type),
                        k.required ? "yes" : "no", cell(def_text), cell(describe_allowed(k)),
                        cell(k.description));
    }
    md += "\n";
  }
  return md;
}

// ---------------------------------------------------------------------------------------
// ConfigSection

const ConfigSection::Entry& ConfigSection::entry(std::string_view key) const {
  auto it = entries_.find(key);
  if (it == entries_.end())
    throw std::out_of_range(fmt::format("config [{}] has no value for key '{}'", name_, key));
  return it->second;
}

namespace {
[[noreturn]] void wrong_access(std::string_view section, std::string_view key, const ConfigValue& v,
                               std::string_view wanted) {
  throw std::invalid_argument(
      fmt::format("config {}.{} is a {}, not a {}", section, key, value_type_name(v), wanted));
}
}  // namespace

double ConfigSection::get_float(std::string_view key) const {
  const auto& v = entry(key).value;
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  wrong_access(name_, key, v, "float");
}

std::int64_t ConfigSection::get_int(std::string_view key) const {
  const auto& v = entry(key).value;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  wrong_access(name_, key, v, "integer");
}

bool ConfigSection::get_bool(std::string_view key) const {
  const auto& v = entry(key).value;
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  wrong_access(name_, key, v, "boolean");
}

const std::string& ConfigSection::get_string(std::string_view key) const {
  const auto& v = entry(key).value;
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  wrong_access(name_, key, v, "string");
}

const std::vector<double>& ConfigSection::get_float_array(std::string_view key) const {
  const auto& v = entry(key).value;
  if (const auto* a = std::get_if<std::vector<double>>(&v)) return *a;
  wrong_access(name_, key, v, "array of floats");
}

const std::vector<std::string>& ConfigSection::get_string_array(std::string_view key) const {
  const auto& v = entry(key).value;
  if (const auto* a = std::get_if<std::vector<std::string>>(&v)) return *a;
  wrong_access(name_, key, v, "array of strings");
}

bool ConfigSection::given(std::string_view key) const {
  auto it = entries_.find(key);
  return it != entries_.end() && it->second.given;
}

bool ConfigSection::has(std::string_view key) const {
  return entries_.count(key) > 0;
}

std::string ConfigSection::origin(std::string_view key) const {
  return entry(key).origin;
}

// ---------------------------------------------------------------------------------------
// The validator: walks parsed documents against the schema and collects issues.

namespace {

struct Where {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key_path;
};

struct Given {
  ConfigValue value;
  std::string origin;
};

struct SectionState {
  bool present = false;
  bool where_from_main = false;
  bool include_failed = false;  ///< its included file was unreadable: skip missing-key checks
  Where where;                  ///< the table header, for "missing required key" messages
  std::map<std::string, Given, std::less<>> values;
  std::set<std::string, std::less<>> invalid;  ///< given but rejected: not also "missing"
};

class Validator {
 public:
  Validator(const Schema& schema, std::string source_name, fs::path base_dir)
      : schema_(schema), source_name_(std::move(source_name)), base_dir_(std::move(base_dir)) {}

  void run(std::string_view text, const std::vector<std::string>& overrides) {
    base_dirs_[source_name_] = base_dir_;
    // The main file itself, so that an include leading back to it is a cycle.
    std::error_code ec;
    const fs::path self = base_dir_.empty() || fs::path(source_name_).is_absolute()
                              ? fs::path(source_name_)
                              : base_dir_ / fs::path(source_name_).filename();
    if (!source_name_.empty() && fs::is_regular_file(self, ec))
      include_stack_.push_back(fs::weakly_canonical(self, ec).string());
    const toml::table* root = parse_doc(text, source_name_);
    if (!root) {
      main_failed = true;
      return;
    }
    walk(*root, "", 0);
    for (const auto& o : overrides) apply_override(o);
  }

  std::vector<ConfigIssue> issues;
  bool main_failed = false;  ///< the main text is not TOML: nothing else can be checked
  std::map<std::string, SectionState, std::less<>> sections;
  std::map<std::string, std::vector<SectionState>, std::less<>> repeated;

  void add_issue(const Where& w, std::string message) {
    issues.push_back(ConfigIssue{w.file, w.line, w.column, w.key_path, std::move(message)});
  }

 private:
  /// Source position of a parsed node, in the columns of the original text.
  Where where(const toml::source_region& src, std::string key_path) const {
    std::string file = src.path ? *src.path : source_name_;
    const int line = static_cast<int>(src.begin.line);
    int column = static_cast<int>(src.begin.column);
    if (auto it = columns_.find(file); it != columns_.end())
      column = text_column(it->second, line, column);
    return Where{std::move(file), line, column, std::move(key_path)};
  }

  Where at(const toml::node& n, std::string key_path) const {
    return where(n.source(), std::move(key_path));
  }

  Where at_key(const toml::key& k, std::string key_path) const {
    if (k.source().begin.line == 0) return Where{source_name_, 0, 0, std::move(key_path)};
    return where(k.source(), std::move(key_path));
  }

  static std::string origin_text(const Where& w) {
    if (w.file == "--set") return "--set";
    return fmt::format("{}:{}:{}", w.file, w.line, w.column);
  }

  static std::string join_path(const std::string& prefix, std::string_view key) {
    return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
  }

  bool has_sections_under(const std::string& prefix) const {
    const std::string p = prefix + ".";
    return std::any_of(schema_.sections.begin(), schema_.sections.end(),
                       [&](const SectionSpec& s) { return s.name.rfind(p, 0) == 0; });
  }

  std::vector<std::string> section_names() const {
    std::vector<std::string> names;
    for (const auto& s : schema_.sections) names.push_back(s.name);
    return names;
  }

  /// Parses one document; a syntax error becomes an issue at its own line and column.
  const toml::table* parse_doc(std::string_view text, const std::string& name) {
    auto parsed = parse_toml(text, name);
    if (auto* err = std::get_if<TomlSyntaxError>(&parsed)) {
      add_issue(Where{name, err->line, err->column, ""},
                fmt::format("TOML syntax error: {}", err->message));
      return nullptr;
    }
    auto& doc = std::get<ParsedToml>(parsed);
    columns_[name] = std::move(doc.columns);
    docs_.push_back(std::make_unique<toml::table>(std::move(doc.table)));
    return docs_.back().get();
  }

  // ---- value conversion -------------------------------------------------------------

  bool check_range(const KeySpec& spec, double v, const Where& w) {
    bool ok = true;
    if (spec.min && (spec.min_exclusive ? !(v > *spec.min) : !(v >= *spec.min))) ok = false;
    if (spec.max && (spec.max_exclusive ? !(v < *spec.max) : !(v <= *spec.max))) ok = false;
    if (!ok) {
      const bool low = spec.min && (spec.min_exclusive ? !(v > *spec.min) : !(v >= *spec.min));
      add_issue(w, fmt::format("{} is {} (allowed: {})", format_number(v),
                               low ? "too small" : "too large", describe_allowed(spec)));
    }
    return ok;
  }

  std::optional<double> as_number(const KeySpec& spec, const toml::node& n, const Where& w,
                                  std::string_view what) {
    double v = 0.0;
    if (const auto* f = n.as_floating_point()) {
      v = f->get();
    } else if (const auto* i = n.as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      add_issue(w, fmt::format("{}, got {} (allowed: {})", what, describe_node(n),
                               describe_allowed(spec)));
      return std::nullopt;
    }
    if (!std::isfinite(v)) {
      add_issue(w, fmt::format("{} is not a finite number (allowed: {})", format_number(v),
                               describe_allowed(spec)));
      return std::nullopt;
    }
    if (!check_range(spec, v, w)) return std::nullopt;
    return v;
  }

  std::optional<std::string> as_allowed_string(const KeySpec& spec, const toml::node& n,
                                               const Where& w, std::string_view what) {
    const auto* s = n.as_string();
    if (!s) {
      add_issue(
          w, fmt::format("{}, got {}{}", what, describe_node(n),
                         spec.allowed.empty() ? "" : " (allowed: " + describe_allowed(spec) + ")"));
      return std::nullopt;
    }
    const std::string& text = s->get();
    if (!spec.allowed.empty() &&
        std::find(spec.allowed.begin(), spec.allowed.end(), text) == spec.allowed.end()) {
      const std::string hint = did_you_mean(text, spec.allowed);
      add_issue(w, fmt::format("\"{}\" is not an allowed value{} (allowed: {})", shorten(text),
                               hint.empty() ? "" : fmt::format(", did you mean \"{}\"?", hint),
                               describe_allowed(spec)));
      return std::nullopt;
    }
    return text;
  }

  /// Element location: its own position in a file, or the override for --set.
  Where element_where(const toml::node& e, const Where& w, std::size_t i) const {
    if (w.file == "--set") return w;
    return at(e, fmt::format("{}[{}]", w.key_path, i));
  }

  std::optional<ConfigValue> convert(const KeySpec& spec, const toml::node& n, const Where& w) {
    switch (spec.type) {
      case ValueType::Float: {
        auto v = as_number(spec, n, w, expected_phrase(spec.type));
        if (!v) return std::nullopt;
        return ConfigValue{*v};
      }
      case ValueType::Integer: {
        const auto* i = n.as_integer();
        if (!i) {
          const auto* s = n.as_string();
          const std::string digits = s ? s->get() : std::string();
          const bool big = !digits.empty() &&
                           digits.find_first_not_of("0123456789", digits[0] == '-' ? 1 : 0) ==
                               std::string::npos &&
                           digits != "-";
          add_issue(w, big ? fmt::format("{} is too large for an integer (allowed: {})", digits,
                                         describe_allowed(spec))
                           : fmt::format("expected an integer, got {} (allowed: {})",
                                         describe_node(n), describe_allowed(spec)));
          return std::nullopt;
        }
        if (!check_range(spec, static_cast<double>(i->get()), w)) return std::nullopt;
        return ConfigValue{static_cast<std::int64_t>(i->get())};
      }
      case ValueType::Boolean: {
        const auto* b = n.as_boolean();
        if (!b) {
          add_issue(w, fmt::format("expected a boolean (true or false), got {}", describe_node(n)));
          return std::nullopt;
        }
        return ConfigValue{b->get()};
      }
      case ValueType::String: {
        auto s = as_allowed_string(spec, n, w, expected_phrase(spec.type));
        if (!s) return std::nullopt;
        return ConfigValue{std::move(*s)};
      }
      case ValueType::FloatArray: {
        const auto* a = n.as_array();
        if (!a) {
          add_issue(w, fmt::format("expected an array of floats, got {} (allowed: {})",
                                   describe_node(n), describe_allowed(spec)));
          return std::nullopt;
        }
        std::vector<double> out;
        bool ok = true;
        for (std::size_t i = 0; i < a->size(); ++i) {
          const Where ew = element_where((*a)[i], w, i);
          auto v = as_number(spec, (*a)[i], ew, fmt::format("element {}: expected a float", i));
          if (v)
            out.push_back(*v);
          else
            ok = false;
        }
        if (!ok) return std::nullopt;
        return ConfigValue{std::move(out)};
      }
      case ValueType::StringArray: {
        const auto* a = n.as_array();
        if (!a) {
          add_issue(w, fmt::format("expected an array of strings, got {}", describe_node(n)));
          return std::nullopt;
        }
        std::vector<std::string> out;
        bool ok = true;
        for (std::size_t i = 0; i < a->size(); ++i) {
          const Where ew = element_where((*a)[i], w, i);
          auto s =
              as_allowed_string(spec, (*a)[i], ew, fmt::format("element {}: expected a string", i));
          if (s)
            out.push_back(std::move(*s));
          else
            ok = false;
        }
        if (!ok) return std::nullopt;
        return ConfigValue{std::move(out)};
      }
    }
    return std::nullopt;
  }

  // ---- tree walk --------------------------------------------------------------------

  void set_where(SectionState& st, const toml::node& table, const std::string& name, int depth) {
    if (!st.present || (depth == 0 && !st.where_from_main)) {
      st.where = at(table, name);
      st.where_from_main = depth == 0;
    }
    st.present = true;
  }

  void register_keys(const SectionSpec& spec, const toml::table& t, SectionState& st) {
    for (const auto& [k, v] : t) {
      const KeySpec* ks = find_key(spec, k.str());
      if (!ks) continue;
      const Where w = at(v, join_path(spec.name, k.str()));
      if (auto value = convert(*ks, v, w))
        st.values[ks->name] = Given{*value, origin_text(w)};
      else
        st.invalid.insert(ks->name);
    }
  }

  void add_section(const SectionSpec& spec, const toml::table& t, int depth) {
    set_where(sections[spec.name], t, spec.name, depth);
    if (spec.includable && !find_key(spec, "file"))
      if (const toml::node* f = t.get("file")) include(spec, *f, depth);
    register_keys(spec, t, sections[spec.name]);
  }

  void add_repeated(const SectionSpec& spec, const toml::table& t, int depth) {
    SectionState st;
    set_where(st, t, spec.name, depth);
    register_keys(spec, t, st);
    for (const auto& [k, v] : t) {
      if (find_key(spec, k.str())) continue;
      report_unknown_key(spec, k);
    }
    repeated[spec.name].push_back(std::move(st));
  }

  void report_unknown_key(const SectionSpec& spec, const toml::key& k) {
    const std::string_view key = k.str();
    std::vector<std::string> candidates = key_names(spec);
    if (spec.includable && !spec.repeated) candidates.push_back("file");
    const std::string hint = did_you_mean(key, candidates);
    std::string msg = fmt::format("unknown key '{}' in [{}]", key, spec.name);
    if (!hint.empty())
      msg += fmt::format(" (did you mean '{}'?)", hint);
    else if (!candidates.empty())
      msg += " (allowed keys: " + join(candidates, ", ") + ")";
    add_issue(at_key(k, join_path(spec.name, key)), std::move(msg));
  }

  void report_unknown_section(const std::string& path, const toml::node& v) {
    const std::string hint = did_you_mean(path, section_names());
    std::string msg = fmt::format("unknown section [{}]", path);
    if (!hint.empty())
      msg += fmt::format(" (did you mean [{}]?)", hint);
    else
      msg += " (known sections: " + join(section_names(), ", ") + ")";
    add_issue(at(v, path), std::move(msg));
  }

  /// Walks the children of table `t` found at dotted `prefix` ("" for the root).
  void walk(const toml::table& t, const std::string& prefix, int depth) {
    const SectionSpec* self = prefix.empty() ? nullptr : schema_.find_section(prefix);
    if (self && self->repeated) self = nullptr;
    for (const auto& [key, v] : t) {
      const std::string_view k = key.str();
      if (self && (find_key(*self, k) || (self->includable && k == "file"))) continue;
      const std::string child = join_path(prefix, k);
      if (const SectionSpec* spec = schema_.find_section(child)) {
        if (spec->repeated) {
          const auto* arr = v.as_array();
          if (arr && std::all_of(arr->begin(), arr->end(),
                                 [](const toml::node& e) { return e.is_table(); })) {
            for (const auto& e : *arr) add_repeated(*spec, *e.as_table(), depth);
          } else {
            add_issue(at(v, child),
                      fmt::format("[[{0}]] is a repeated section: write each entry as a [[{0}]] "
                                  "table, got {1}",
                                  child, describe_node(v)));
          }
        } else if (const auto* sub = v.as_table()) {
          add_section(*spec, *sub, depth);
          walk(*sub, child, depth);
        } else if (const auto* arr = v.as_array(); arr && arr->is_array_of_tables()) {
          add_issue(at(v, child), fmt::format("[{0}] is not a repeated section: write [{0}], "
                                              "not [[{0}]]",
                                              child));
        } else {
          add_issue(at(v, child),
                    fmt::format("expected the table [{}], got {}", child, describe_node(v)));
        }
      } else if (has_sections_under(child)) {
        if (const auto* sub = v.as_table())
          walk(*sub, child, depth);
        else
          add_issue(at(v, child), fmt::format("expected the table [{}] (it holds sections), got {}",
                                              child, describe_node(v)));
      } else if (self && !v.is_table() && !(v.is_array() && v.as_array()->is_array_of_tables())) {
        report_unknown_key(*self, key);
      } else if (!v.is_table() && !(v.is_array() && v.as_array()->is_array_of_tables())) {
        const std::string hint = did_you_mean(child, section_names());
        add_issue(
            at_key(key, child),
            fmt::format("unknown key '{}' outside any section{}", child,
                        hint.empty() ? " (every key belongs in a [section])"
                                     : fmt::format(" (did you mean the section [{}]?)", hint)));
      } else {
        report_unknown_section(child, v);
      }
    }
  }

  // ---- includes ---------------------------------------------------------------------

  const toml::table* load_included(const fs::path& path, const std::string& canon, const Where& w) {
    if (auto it = included_.find(canon); it != included_.end()) return it->second;
    // Only regular files of config size: a device, FIFO or directory would hang or mislead.
    std::error_code ec;
    const auto status = fs::status(path, ec);
    std::string why;
    if (!fs::exists(status))
      why = "does not exist";
    else if (!fs::is_regular_file(status))
      why = "is not a regular file";
    else if (fs::file_size(path, ec) > kMaxIncludeBytes)
      why = fmt::format("is larger than {} MB", kMaxIncludeBytes >> 20);
    std::ifstream in;
    if (why.empty()) {
      in.open(path, std::ios::binary);
      if (!in) why = "cannot be read";
    }
    if (!why.empty()) {
      add_issue(w, fmt::format("included file '{}' {}", path.string(), why));
      included_[canon] = nullptr;
      return nullptr;
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string name = path.string();
    base_dirs_[name] = path.parent_path();
    const toml::table* doc = parse_doc(ss.str(), name);
    included_[canon] = doc;
    return doc;
  }

  void include(const SectionSpec& spec, const toml::node& fnode, int depth) {
    const Where w = at(fnode, spec.name + ".file");
    const auto* s = fnode.as_string();
    if (!s || s->get().empty()) {
      add_issue(w, fmt::format("expected the path of a TOML file to include, got {}",
                               describe_node(fnode)));
      return;
    }
    if (depth + 1 > kMaxIncludeDepth) {
      add_issue(w, fmt::format("includes nested more than {} deep", kMaxIncludeDepth));
      return;
    }
    fs::path p(s->get());
    if (p.is_relative()) {
      auto it = base_dirs_.find(w.file);
      const fs::path base = it != base_dirs_.end() ? it->second : fs::path{};
      p = (base / p).lexically_normal();
    }
    std::error_code ec;
    std::string canon = fs::weakly_canonical(p, ec).string();
    if (ec) canon = p.string();
    if (std::find(include_stack_.begin(), include_stack_.end(), canon) != include_stack_.end()) {
      add_issue(w, fmt::format("include cycle: '{}' is already being read", p.string()));
      return;
    }
    const toml::table* doc = load_included(p, canon, w);
    if (!doc) {
      sections[spec.name].include_failed = true;
      return;
    }
    const toml::node* n = doc;
    for (const auto& part : split_dots(spec.name)) {
      n = n->is_table() ? n->as_table()->get(part) : nullptr;
      if (!n) break;
    }
    if (!n) {
      add_issue(w, fmt::format("included file '{}' has no [{}] table", p.string(), spec.name));
      sections[spec.name].include_failed = true;
      return;
    }
    const auto* table = n->as_table();
    if (!table) {
      add_issue(at(*n, spec.name),
                fmt::format("expected the table [{}], got {}", spec.name, describe_node(*n)));
      return;
    }
    include_stack_.push_back(canon);
    add_section(spec, *table, depth + 1);
    walk(*table, spec.name, depth + 1);
    include_stack_.pop_back();
  }

  // ---- overrides --------------------------------------------------------------------

  void apply_override(const std::string& raw) {
    const std::string text(trim(raw));
    Where w{"--set", 0, 0, text};
    if (!valid_utf8(text)) {
      w.key_path = shorten(text);
      add_issue(w, "not valid UTF-8 text");
      return;
    }
    const auto eq = text.find('=');
    const std::string path(eq == std::string::npos ? std::string_view(text)
                                                   : trim(std::string_view(text).substr(0, eq)));
    const auto dot = path.rfind('.');
    if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 == path.size()) {
      add_issue(w, "expected section.key=value (e.g. material.porosity=0.2)");
      return;
    }
    const std::string section = path.substr(0, dot);
    const std::string key = path.substr(dot + 1);
    const std::string value(trim(std::string_view(text).substr(eq + 1)));
    const SectionSpec* spec = schema_.find_section(section);
    if (!spec) {
      const std::string hint = did_you_mean(section, section_names());
      add_issue(w,
                fmt::format("unknown section [{}]{}", section,
                            hint.empty() ? " (known sections: " + join(section_names(), ", ") + ")"
                                         : fmt::format(" (did you mean [{}]?)", hint)));
      return;
    }
    if (spec->repeated) {
      add_issue(w, fmt::format("[[{}]] is a repeated section: its keys cannot be set with --set",
                               section));
      return;
    }
    const KeySpec* ks = find_key(*spec, key);
    if (!ks) {
      const std::string hint = did_you_mean(key, key_names(*spec));
      add_issue(w,
                fmt::format("unknown key '{}' in [{}]{}", key, section,
                            hint.empty() ? " (allowed keys: " + join(key_names(*spec), ", ") + ")"
                                         : fmt::format(" (did you mean '{}'?)", hint)));
      return;
    }
    // The value in TOML syntax; anything that is not one TOML value is a bare string.
    // It is screened like a file (toml++ must not see what it mishandles).
    auto doc = std::make_unique<toml::table>();
    auto parsed = parse_toml("v = " + value, "--set");
    if (auto* t = std::get_if<ParsedToml>(&parsed); t && t->table.size() == 1 && t->table.get("v"))
      *doc = std::move(t->table);
    else
      doc->insert("v", value);
    const toml::node* node = doc->get("v");
    docs_.push_back(std::move(doc));
    auto& st = sections[section];
    if (!st.present) st.where = Where{source_name_, 0, 0, section};
    st.present = true;
    if (auto v = convert(*ks, *node, w))
      st.values[key] = Given{*v, "--set"};
    else
      st.invalid.insert(key);
  }

  const Schema& schema_;
  std::string source_name_;
  fs::path base_dir_;
  std::deque<std::unique_ptr<toml::table>> docs_;  ///< parsed documents, kept alive
  /// per document name: text column of each ASCII-form column, line by line
  std::map<std::string, std::vector<std::vector<int>>, std::less<>> columns_;
  std::map<std::string, const toml::table*> included_;
  std::map<std::string, fs::path> base_dirs_;  ///< source name -> directory for includes
  std::vector<std::string> include_stack_;
};

}  // namespace

// ---------------------------------------------------------------------------------------
// Config

Config Config::load(const fs::path& file, const Schema& schema,
                    const std::vector<std::string>& overrides) {
  // a regular file of config size only: /dev/zero would be read without end, a FIFO block
  if (const std::string why = input_file_problem(file, kMaxConfigBytes); !why.empty()) {
    throw ConfigError(
        {ConfigIssue{file.string(), 0, 0, "",
                     why == "is a directory, not a file" ? "is a directory, not a config file"
                     : why == "does not exist"           ? "config file does not exist"
                                                         : "config file " + why}});
  }
  std::string text;
  try {
    text = read_input_file(file, "config file", kMaxConfigBytes);
  } catch (const InputError&) {
    throw ConfigError({ConfigIssue{file.string(), 0, 0, "", "cannot read the config file"}});
  }
  Config c = parse(text, file.string(), schema, overrides, file.parent_path());
  c.source_file_ = file;
  return c;
}

Config Config::parse(std::string_view text, std::string_view source_name, const Schema& schema,
                     const std::vector<std::string>& overrides, const fs::path& base_dir) {
  Validator v(schema, std::string(source_name), base_dir);
  v.run(text, overrides);

  Config c;
  c.source_file_ = fs::path(source_name);
  const auto build = [&](const SectionSpec& spec, const SectionState& st) {
    ConfigSection sec;
    sec.name_ = spec.name;
    for (const auto& k : spec.keys) {
      if (auto it = st.values.find(k.name); it != st.values.end()) {
        sec.entries_[k.name] = ConfigSection::Entry{it->second.value, it->second.origin, true};
      } else if (k.required && !st.include_failed && !st.invalid.count(k.name)) {
        Where w = st.where;
        v.add_issue(
            Where{w.file, w.line, w.column, spec.name + "." + k.name},
            fmt::format("missing required key{} (allowed: {})",
                        k.description.empty() ? "" : " — " + k.description, describe_allowed(k)));
      } else if (!std::holds_alternative<std::monostate>(k.default_value)) {
        sec.entries_[k.name] = ConfigSection::Entry{normalised_default(k), "default", false};
      }
    }
    return sec;
  };
  for (const auto& spec : v.main_failed ? std::vector<SectionSpec>{} : schema.sections) {
    if (spec.repeated) {
      auto it = v.repeated.find(spec.name);
      if (it == v.repeated.end() || it->second.empty()) {
        if (spec.required)
          v.add_issue(
              Where{std::string(source_name), 0, 0, spec.name},
              fmt::format("missing required section [[{}]] (at least one entry){}", spec.name,
                          spec.description.empty() ? "" : " — " + spec.description));
        continue;
      }
      auto& list = c.repeated_[spec.name];
      for (const auto& st : it->second) list.push_back(build(spec, st));
      c.section_order_.push_back(spec.name);
    } else {
      auto it = v.sections.find(spec.name);
      if (it == v.sections.end() || !it->second.present) {
        if (spec.required)
          v.add_issue(Where{std::string(source_name), 0, 0, spec.name},
                      fmt::format("missing required section [{}]{}", spec.name,
                                  spec.description.empty() ? "" : " — " + spec.description));
        continue;
      }
      c.sections_[spec.name] = build(spec, it->second);
      c.section_order_.push_back(spec.name);
    }
  }

  if (!v.issues.empty()) {
    auto issues = std::move(v.issues);
    const std::string main(source_name);
    const auto rank = [&](const ConfigIssue& i) {
      return std::make_tuple(i.file == "--set" ? 2
                             : i.file == main  ? 0
                                               : 1,
                             i.file, i.line, i.column);
    };
    std::stable_sort(issues.begin(), issues.end(),
                     [&](const ConfigIssue& a, const ConfigIssue& b) { return rank(a) < rank(b); });
    const auto same = [](const ConfigIssue& a, const ConfigIssue& b) {
      return a.to_string() == b.to_string();
    };
    issues.erase(std::unique(issues.begin(), issues.end(), same), issues.end());
    throw ConfigError(std::move(issues));
  }
  return c;
}

bool Config::has_section(std::string_view name) const {
  return sections_.count(name) > 0 || repeated_.count(name) > 0;
}

const ConfigSection& Config::section(std::string_view name) const {
  if (auto it = sections_.find(name); it != sections_.end()) return it->second;
  if (repeated_.count(name))
    throw std::out_of_range(
        fmt::format("config section [[{}]] is repeated: use sections(\"{}\")", name, name));
  throw std::out_of_range(fmt::format("config has no section [{}]", name));
}

const std::vector<ConfigSection>& Config::sections(std::string_view name) const {
  static const std::vector<ConfigSection> empty;
  if (auto it = repeated_.find(name); it != repeated_.end()) return it->second;
  if (sections_.count(name))
    throw std::out_of_range(
        fmt::format("config section [{}] is not repeated: use section(\"{}\")", name, name));
  return empty;
}

namespace {
std::pair<std::string_view, std::string_view> split_dotted(std::string_view dotted) {
  const auto dot = dotted.rfind('.');
  if (dot == std::string_view::npos)
    throw std::out_of_range(
        fmt::format("config key '{}' has no section (use section.key)", dotted));
  return {dotted.substr(0, dot), dotted.substr(dot + 1)};
}
}  // namespace

double Config::get_float(std::string_view dotted) const {
  auto [s, k] = split_dotted(dotted);
  return section(s).get_float(k);
}
std::int64_t Config::get_int(std::string_view dotted) const {
  auto [s, k] = split_dotted(dotted);
  return section(s).get_int(k);
}
bool Config::get_bool(std::string_view dotted) const {
  auto [s, k] = split_dotted(dotted);
  return section(s).get_bool(k);
}
const std::string& Config::get_string(std::string_view dotted) const {
  auto [s, k] = split_dotted(dotted);
  return section(s).get_string(k);
}

nlohmann::json Config::to_json(bool with_origin) const {
  nlohmann::json root = nlohmann::json::object();
  const auto slot = [&](const std::string& name) -> nlohmann::json& {
    nlohmann::json* j = &root;
    for (const auto& part : split_dots(name)) {
      if (!j->contains(part)) (*j)[part] = nlohmann::json::object();
      j = &(*j)[part];
    }
    return *j;
  };
  const auto section_json = [&](const ConfigSection& s) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& [k, e] : s.entries_) {
      if (with_origin)
        o[k] = {{"value", to_json_value(e.value)}, {"origin", e.origin}};
      else
        o[k] = to_json_value(e.value);
    }
    return o;
  };
  for (const auto& name : section_order_) {
    if (auto it = repeated_.find(name); it != repeated_.end()) {
      nlohmann::json arr = nlohmann::json::array();
      for (const auto& s : it->second) arr.push_back(section_json(s));
      slot(name) = std::move(arr);
    } else {
      nlohmann::json& o = slot(name);
      const nlohmann::json values = section_json(sections_.at(name));
      for (const auto& [k, val] : values.items()) o[k] = val;
    }
  }
  return root;
}

std::string Config::to_toml() const {
  std::string out;
  const auto keys = [&](const ConfigSection& s) {
    for (const auto& [k, e] : s.entries_)
      out += fmt::format("{} = {}\n", toml_key(k), toml_value_text(e.value));
  };
  for (const auto& name : section_order_) {
    if (!out.empty()) out += "\n";
    if (auto it = repeated_.find(name); it != repeated_.end()) {
      for (std::size_t i = 0; i < it->second.size(); ++i) {
        if (i) out += "\n";
        out += fmt::format("[[{}]]\n", toml_table_name(name));
        keys(it->second[i]);
      }
    } else {
      out += fmt::format("[{}]\n", toml_table_name(name));
      keys(sections_.at(name));
    }
  }
  return out;
}

std::string toml_quote(std::string_view text) {
  std::string q = "\"";
  for (const char c : text) {
    if (c == '\\' || c == '"') {
      q += '\\';
      q += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      q += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(c)));
    } else {
      q += c;
    }
  }
  return q + "\"";
}

}  // namespace arenite::io
