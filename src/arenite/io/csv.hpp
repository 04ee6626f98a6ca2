// io/csv.hpp — strict numeric CSV reading (lab curves, PSA load steps, user data).
//
// Promise: read_numeric_csv returns only a fully valid table or throws InputError whose
// message names the file, the 1-based row (the header is row 1) and the column (name and
// 1-based index): missing required column, non-numeric or empty cell, a row with a
// different number of fields than the header, an empty file, fewer rows than required.
// Blank lines and lines starting with '#' are skipped (they keep their row numbers).
// Extra columns beyond the required ones are allowed and kept. Column names must be
// non-empty, unique and free of control characters; NaN and infinity are refused as
// non-finite; CRLF line ends, a UTF-8 byte-order mark and "quoted" names are accepted.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace arenite::io {

struct CsvTable {
  std::filesystem::path file;
  std::vector<std::string> header;           ///< trimmed column names, in file order
  std::vector<std::vector<double>> columns;  ///< columns[c][r], same order as header
  std::vector<int> source_rows;              ///< 1-based file row of each data row
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  /// Column by name; throws InputError naming the file and the available columns.
  const std::vector<double>& column(std::string_view name) const;
  bool has_column(std::string_view name) const;
};

/// Reads a comma-separated file with one header row and numeric data rows.
CsvTable read_numeric_csv(const std::filesystem::path& file,
                          const std::vector<std::string>& required_columns = {},
                          std::size_t min_rows = 1);
/// Same, from text (the name stands in for the file in messages). Used by the fuzzer.
CsvTable parse_numeric_csv(std::string_view text, std::string_view source_name,
                           const std::vector<std::string>& required_columns = {},
                           std::size_t min_rows = 1);

/// Formats a table as CSV text with full round-trip precision (%.17g).
std::string format_csv(const std::vector<std::string>& header,
                       const std::vector<std::vector<double>>& columns);

}  // namespace arenite::io
