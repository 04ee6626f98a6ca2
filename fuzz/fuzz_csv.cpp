// fuzz/fuzz_csv.cpp — libFuzzer target for parse_numeric_csv.
//
// The first byte picks the required columns and the minimum row count; the rest is the CSV
// text. Allowed outcomes: a table, or InputError. A returned table must be consistent (one
// value per column per row, finite values, a source row per data row, increasing) and, when
// its header survives formatting unchanged, format_csv must re-parse to the same numbers.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "arenite/io/csv.hpp"
#include "arenite/io/errors.hpp"

namespace {

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_csv: %s\n", what);
  std::abort();
}

/// Header names that format_csv writes back unchanged (parsing trims and unquotes them).
bool header_round_trips(const std::vector<std::string>& header) {
  for (const auto& h : header) {
    if (h.empty() || h.front() == '"' || h.back() == '"' || h.front() == '#') return false;
    if (h.rfind("\xEF\xBB\xBF", 0) == 0) return false;  // a leading BOM is dropped on reading
    if (h.front() == ' ' || h.back() == ' ' || h.front() == '\t' || h.back() == '\t') return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const unsigned mode = data[0];
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  std::vector<std::string> required;
  if (mode & 1) required.push_back("time_s");
  if (mode & 2) required.push_back("load_n");
  const std::size_t min_rows = (mode >> 2) & 3;
  try {
    const auto t = arenite::io::parse_numeric_csv(text, "fuzz.csv", required, min_rows);
    if (t.columns.size() != t.header.size()) finding("columns and header differ in count");
    if (t.rows() < min_rows) finding("fewer rows than required");
    if (t.source_rows.size() != t.rows()) finding("source_rows size differs from rows()");
    for (std::size_t r = 1; r < t.source_rows.size(); ++r)
      if (t.source_rows[r] <= t.source_rows[r - 1]) finding("source rows not increasing");
    for (const auto& name : required)
      if (!t.has_column(name)) finding("required column missing from a valid table");
    for (const auto& col : t.columns) {
      if (col.size() != t.rows()) finding("ragged columns in a valid table");
      for (double v : col)
        if (!std::isfinite(v)) finding("non-finite value in a valid table");
    }
    if (header_round_trips(t.header) && !t.header.empty()) {
      const std::string again = arenite::io::format_csv(t.header, t.columns);
      const auto u = arenite::io::parse_numeric_csv(again, "again.csv", required, min_rows);
      if (u.header != t.header || u.columns != t.columns) finding("format_csv round trip differs");
    }
  } catch (const arenite::InputError&) {
    // expected for bad input
  }
  return 0;
}
