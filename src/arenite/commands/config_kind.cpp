// commands/config_kind.cpp — see config_kind.hpp.
#include "arenite/commands/config_kind.hpp"

#include <fmt/format.h>

#include <cctype>
#include <set>

#include "arenite/io/errors.hpp"
#include "arenite/io/input_file.hpp"

namespace arenite::commands {
namespace {
namespace fs = std::filesystem;

/// Table names in the file ([a.b] and [[a.b]] headers; comments and strings are not
/// parsed: this only routes the file to its schema, which then validates it properly).
std::set<std::string> table_names(const fs::path& file) {
  // read as the command would (a regular file under the config cap), scanned by hand: a
  // std::regex recursed once per character and overflowed the stack on a 40 KB header
  const std::string text = io::read_input_file(file, "config file", io::kMaxConfigBytes);
  std::set<std::string> names;
  const auto is_name = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '.' || c == '-';
  };
  const auto is_blank = [](char c) { return c == ' ' || c == '\t'; };
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::size_t i = pos;
    while (i < end && is_blank(text[i])) ++i;
    if (i < end && text[i] == '[') {
      ++i;
      if (i < end && text[i] == '[') ++i;
      while (i < end && is_blank(text[i])) ++i;
      const std::size_t start = i;
      while (i < end && is_name(text[i])) ++i;
      const std::size_t stop = i;
      while (i < end && is_blank(text[i])) ++i;
      if (stop > start && i < end && text[i] == ']') names.insert(text.substr(start, stop - start));
    }
    pos = end + 1;
  }
  return names;
}

}  // namespace

std::string config_kind(const fs::path& file) {
  const auto names = table_names(file);
  auto has = [&](const char* n) {
    for (const auto& s : names)
      if (s == n || s.rfind(std::string(n) + ".", 0) == 0) return true;
    return false;
  };
  if (has("calibration") || has("targets")) return "calibrate";
  if (has("test")) return "run";
  for (const char* lab : {"lab", "photo_stress", "ultrasound", "petrophysics", "compression_test",
                          "triaxial_peak", "grain"})
    if (has(lab)) return "lab";
  if (has("sample")) return "sample";
  if (has("material")) return "material";
  throw InputError(
      fmt::format("{}: cannot tell which command this configuration is for: it has none of [test] "
                  "(arenite run), "
                  "[sample] (arenite sample), "
                  "[lab]/[photo_stress]/[ultrasound]/[petrophysics]/[compression_test] (arenite "
                  "lab), [material]; "
                  "name it with --kind run|sample|lab|material|calibrate",
                  file.string()));
}

}  // namespace arenite::commands
