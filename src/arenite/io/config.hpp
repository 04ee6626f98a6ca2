// io/config.hpp — validated TOML configuration.
//
// Promise: a Config exists only if the file (plus any `--set` overrides) matched its Schema
// completely. Every problem — unknown key (with a "did you mean" suggestion), wrong type,
// missing required key, value outside its physical range, string not among the allowed
// values, malformed TOML — is collected and thrown at once as one ConfigError (an
// InputError, exit code 2) whose message has one line per problem:
//     FILE:LINE:COLUMN: section.key: what is wrong (allowed: RANGE or VALUES)
// Overrides are reported as   --set section.key=value: what is wrong (allowed: ...)
//
// Sections are TOML tables named with dots ("sample", "sample.clump_mix"); a section
// marked `repeated` is an array of tables ([[ultrasound.sample]]). A section marked
// `includable` may hold `file = "other.toml"`: that file's table of the same name is read
// first (path relative to the including file) and the including section's own keys
// override it — this is how a run config points at a material file. An included file must
// be a regular file; includes nest up to 8 deep and cycles are reported.
//
// The text must be UTF-8 TOML 1.0: raw control characters, invalid UTF-8 and non-ASCII
// characters outside strings and comments are syntax errors with their line and column.
//
// Every spec member has a default member initializer so that designated initializers
// (KeySpec{.name = "porosity", .min = 0.0}) compile cleanly under -Wextra.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "arenite/io/errors.hpp"

namespace arenite::io {

enum class ValueType { Float, Integer, Boolean, String, FloatArray, StringArray };

/// A config value after validation. Integers given for Float keys are widened to double.
using ConfigValue = std::variant<std::monostate, double, std::int64_t, bool, std::string,
                                 std::vector<double>, std::vector<std::string>>;

struct KeySpec {
  std::string name{};  ///< key inside its section, e.g. "bond_normal_strength_mean_mpa"
  ValueType type = ValueType::Float;
  bool required = false;
  ConfigValue default_value{};  ///< used when not required and absent (monostate = no default)
  std::optional<double> min{};  ///< numeric range (also applied to each array element)
  std::optional<double> max{};
  bool min_exclusive = false;
  bool max_exclusive = false;
  std::vector<std::string> allowed{};  ///< allowed strings (empty = any)
  std::string description{};           ///< one line, with the unit: shown in errors and docs
};

struct SectionSpec {
  std::string name{};  ///< dotted table name, e.g. "material" or "sample.clump_mix"
  std::vector<KeySpec> keys{};
  bool required = false;
  bool repeated = false;    ///< [[name]] array of tables
  bool includable = false;  ///< may hold `file = "..."` (see header comment)
  std::string description{};
};

struct Schema {
  std::vector<SectionSpec> sections;
  /// Merges another schema's sections (e.g. material + sample + test make a run config).
  Schema& add(const Schema& other);
  const SectionSpec* find_section(std::string_view name) const;
};

struct ConfigIssue {
  std::string file;  ///< file path, or "--set" for an override
  int line = 0;      ///< 1-based; 0 when unknown
  int column = 0;
  std::string key_path;  ///< "section.key"
  std::string message;
  std::string to_string() const;
};

class ConfigError : public InputError {
 public:
  explicit ConfigError(std::vector<ConfigIssue> issues);
  const std::vector<ConfigIssue>& issues() const { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

/// Read-only view of one validated section (or one entry of a repeated section).
class ConfigSection {
 public:
  double get_float(std::string_view key) const;
  std::int64_t get_int(std::string_view key) const;
  bool get_bool(std::string_view key) const;
  const std::string& get_string(std::string_view key) const;
  const std::vector<double>& get_float_array(std::string_view key) const;
  const std::vector<std::string>& get_string_array(std::string_view key) const;
  /// True when the key was given (in the file, an included file or an override), false
  /// when it is absent or only defaulted.
  bool given(std::string_view key) const;
  /// True when the key has a value (given or defaulted).
  bool has(std::string_view key) const;
  /// "FILE:LINE:COLUMN" where the key was given, "default" or "--set".
  std::string origin(std::string_view key) const;
  const std::string& name() const { return name_; }

 private:
  friend class Config;
  struct Entry {
    ConfigValue value;
    std::string origin;
    bool given = false;
  };
  const Entry& entry(std::string_view key) const;
  std::string name_;
  std::map<std::string, Entry, std::less<>> entries_;
};

class Config {
 public:
  /// Reads and validates `file`; `overrides` are "section.key=value" strings (TOML value
  /// syntax, bare words accepted as strings). Throws ConfigError listing every problem.
  static Config load(const std::filesystem::path& file, const Schema& schema,
                     const std::vector<std::string>& overrides = {});
  /// Same, from text; `source_name` stands in for the file name in messages and relative
  /// includes are resolved against `base_dir`.
  static Config parse(std::string_view text, std::string_view source_name, const Schema& schema,
                      const std::vector<std::string>& overrides = {},
                      const std::filesystem::path& base_dir = {});

  bool has_section(std::string_view name) const;
  /// Throws std::out_of_range for a section not in the schema or absent and not required.
  const ConfigSection& section(std::string_view name) const;
  /// Entries of a repeated section, in file order (empty if absent).
  const std::vector<ConfigSection>& sections(std::string_view name) const;

  /// Dotted access "section.key" for non-repeated sections (section names may contain dots:
  /// the key is the part after the last dot).
  double get_float(std::string_view dotted) const;
  std::int64_t get_int(std::string_view dotted) const;
  bool get_bool(std::string_view dotted) const;
  const std::string& get_string(std::string_view dotted) const;

  const std::filesystem::path& source_file() const { return source_file_; }
  /// The effective configuration (defaults filled in, overrides applied) as JSON, for
  /// summaries and provenance; each value as {"value":..., "origin":"file:line:col"}
  /// when `with_origin`, else plain values.
  nlohmann::json to_json(bool with_origin = false) const;
  /// The effective configuration as TOML text (round-trips through load()).
  std::string to_toml() const;

 private:
  std::filesystem::path source_file_;
  std::map<std::string, ConfigSection, std::less<>> sections_;
  std::map<std::string, std::vector<ConfigSection>, std::less<>> repeated_;
  std::vector<std::string> section_order_;
};

/// Levenshtein-based suggestion among `candidates` (empty when nothing is close).
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

/// Builders for one schema key each (a section's schema then reads one line per key).
/// Numeric ranges: min/max with exclusivity; no default (std::nullopt) means the key has
/// none (required or simply optional).
KeySpec float_key(std::string name, std::optional<double> default_value, std::optional<double> min,
                  bool min_exclusive, std::optional<double> max, bool max_exclusive,
                  std::string description, bool required = false);
KeySpec integer_key(std::string name, std::int64_t default_value, double min, double max,
                    std::string description);
KeySpec string_key(std::string name, std::optional<std::string> default_value,
                   std::vector<std::string> allowed, std::string description,
                   bool required = false);
KeySpec bool_key(std::string name, bool default_value, std::string description);

/// Human-readable allowed range of a key, e.g. "0 < value <= 1" or "one of: ucs, triaxial".
std::string describe_allowed(const KeySpec& spec);

/// Markdown table of a schema (for docs/configuration.md).
std::string schema_to_markdown(const Schema& schema);

/// `text` as a TOML basic string, quotes included: `\` and `"` escaped, control characters
/// as \uXXXX. For values pasted into TOML (a path with a backslash or a quote in it changed
/// meaning or broke the file).
std::string toml_quote(std::string_view text);

}  // namespace arenite::io
