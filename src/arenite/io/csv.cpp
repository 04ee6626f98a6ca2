// io/csv.cpp — strict numeric CSV (see csv.hpp for the promise).
//
// Every problem found is reported (up to a cap) in one InputError, one line each:
//     FILE: row R, column 'NAME' (C): what is wrong
// Numbers are parsed with std::from_chars (locale-independent, whole cell must be used);
// NaN and infinity are refused as non-finite.
#include "arenite/io/csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "arenite/io/errors.hpp"
#include "arenite/io/input_file.hpp"

namespace arenite::io {

namespace {

constexpr std::size_t kMaxReported = 20;

std::string_view trim(std::string_view s) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

/// Removes one pair of surrounding double quotes (spreadsheet exports quote headers).
std::string_view unquote(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') return trim(s.substr(1, s.size() - 2));
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(
        unquote(trim(line.substr(start, comma == line.npos ? line.npos : comma - start))));
    if (comma == line.npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string printable(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 40)) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f)
      out += fmt::format("\\x{:02x}", u);
    else
      out += c;
  }
  if (s.size() > 40) out += "...";
  return out;
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) out += ", ";
    out += fmt::format("'{}'", printable(names[i]));
  }
  return out;
}

constexpr double kMaxCsvMagnitude = 1e30;

/// Parses a whole cell as a finite double; returns an error text or empty on success.
std::string parse_cell(std::string_view cell, double& out) {
  if (cell.empty()) return "empty cell";
  std::string_view digits = cell;
  if (digits.front() == '+') {  // from_chars takes no '+'; allow exactly one
    digits.remove_prefix(1);
    if (digits.empty() || digits.front() == '+' || digits.front() == '-')
      return fmt::format("not a number: '{}'", printable(cell));
  }
  const char* first = digits.data();
  const char* last = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(first, last, out);
  if (ec == std::errc::result_out_of_range)
    return fmt::format("number out of the range of a double: '{}'", printable(cell));
  if (ec != std::errc() || ptr != last) return fmt::format("not a number: '{}'", printable(cell));
  if (!std::isfinite(out)) return fmt::format("non-finite value '{}'", printable(cell));
  return {};
}

class Problems {
 public:
  explicit Problems(std::string file) : file_(std::move(file)) {}
  void add(std::string text) {
    ++count_;
    if (lines_.size() < kMaxReported) lines_.push_back(file_ + ": " + std::move(text));
  }
  bool any() const { return count_ > 0; }
  [[noreturn]] void raise() const {
    std::string msg;
    for (const auto& l : lines_) msg += (msg.empty() ? "" : "\n") + l;
    if (count_ > lines_.size())
      msg += fmt::format("\n{}: ... and {} more problems", file_, count_ - lines_.size());
    throw InputError(msg);
  }

 private:
  std::string file_;
  std::vector<std::string> lines_;
  std::size_t count_ = 0;
};

}  // namespace

const std::vector<double>& CsvTable::column(std::string_view name) const {
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c] == name) return columns[c];
  throw InputError(
      fmt::format("{}: no column '{}' (columns: {})", file.string(), name, join_names(header)));
}

bool CsvTable::has_column(std::string_view name) const {
  return std::find(header.begin(), header.end(), name) != header.end();
}

CsvTable parse_numeric_csv(std::string_view text, std::string_view source_name,
                           const std::vector<std::string>& required_columns, std::size_t min_rows) {
  CsvTable table;
  table.file = std::filesystem::path(source_name);
  Problems problems{std::string(source_name)};
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark

  bool have_header = false;
  int header_row = 0;
  int row = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, nl == text.npos ? text.npos : nl - pos);
    pos = nl == text.npos ? text.size() : nl + 1;
    ++row;
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const auto fields = split_fields(content);

    if (!have_header) {
      have_header = true;
      header_row = row;
      for (std::size_t c = 0; c < fields.size(); ++c) {
        const std::string name(fields[c]);
        const bool control = std::any_of(name.begin(), name.end(), [](char ch) {
          const auto u = static_cast<unsigned char>(ch);
          return (u < 0x20 && ch != '\t') || u == 0x7f;
        });
        if (name.empty()) {
          problems.add(
              fmt::format("row {}, column {}: empty column name in the header", row, c + 1));
        } else if (control) {
          problems.add(fmt::format("row {}, column '{}' ({}): control character in the column name",
                                   row, printable(name), c + 1));
        } else if (std::find(table.header.begin(), table.header.end(), name) !=
                   table.header.end()) {
          problems.add(fmt::format("row {}, column '{}' ({}): duplicate column name", row,
                                   printable(name), c + 1));
        }
        table.header.push_back(name);
      }
      table.columns.assign(table.header.size(), {});
      for (const auto& req : required_columns)
        if (!table.has_column(req))
          problems.add(fmt::format("row {}: missing required column '{}' (columns: {})", row, req,
                                   join_names(table.header)));
      if (problems.any()) problems.raise();
      continue;
    }

    if (fields.size() != table.header.size()) {
      if (fields.size() < table.header.size()) {
        const std::size_t c = fields.size();
        problems.add(
            fmt::format("row {}: {} fields but the header has {}: column '{}' ({}) "
                        "is missing",
                        row, fields.size(), table.header.size(), table.header[c], c + 1));
      } else {
        problems.add(
            fmt::format("row {}: {} fields but the header has {}: extra field at "
                        "column {}",
                        row, fields.size(), table.header.size(), table.header.size() + 1));
      }
      continue;
    }
    bool row_ok = true;
    std::vector<double> values(fields.size());
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const std::string err = parse_cell(fields[c], values[c]);
      if (!err.empty()) {
        problems.add(fmt::format("row {}, column '{}' ({}): {}", row, table.header[c], c + 1, err));
        row_ok = false;
      }
    }
    if (!row_ok) continue;
    for (std::size_t c = 0; c < values.size(); ++c) table.columns[c].push_back(values[c]);
    table.source_rows.push_back(row);
  }

  if (!have_header) {
    problems.add(text.find('\r') != std::string_view::npos &&
                         text.find('\n') == std::string_view::npos
                     ? "its lines end in CR only (classic Mac OS): save it with LF or CRLF line "
                       "endings"
                     : "empty file: no header row");
    problems.raise();
  }
  if (problems.any()) problems.raise();
  if (table.rows() < min_rows) {
    problems.add(fmt::format("{} data row{} after the header (row {}), at least {} required",
                             table.rows(), table.rows() == 1 ? "" : "s", header_row, min_rows));
    problems.raise();
  }
  return table;
}

CsvTable read_numeric_csv(const std::filesystem::path& file,
                          const std::vector<std::string>& required_columns, std::size_t min_rows) {
  if (const std::string why = input_file_problem(file, kMaxCsvBytes); !why.empty())
    throw InputError(fmt::format("{}: cannot open the CSV file: it {}", file.string(), why));
  CsvTable t = parse_numeric_csv(read_input_file(file, "CSV file", kMaxCsvBytes), file.string(),
                                 required_columns, min_rows);
  // no measured quantity in a user's file comes near 1e30 in its unit: a larger value is a
  // typo or a filler, and it overflowed the statistics into NaN messages
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    for (std::size_t r = 0; r < t.columns[c].size(); ++r)
      if (std::fabs(t.columns[c][r]) > kMaxCsvMagnitude)
        throw InputError(fmt::format(
            "{}: row {}, column '{}' ({}): {:g} is beyond any measured value (|value| <= {:g})",
            file.string(), t.source_rows[r], t.header[c], c + 1, t.columns[c][r],
            kMaxCsvMagnitude));
  t.file = file;
  return t;
}

std::string format_csv(const std::vector<std::string>& header,
                       const std::vector<std::vector<double>>& columns) {
  if (header.size() != columns.size())
    throw std::invalid_argument(
        fmt::format("format_csv: {} header names for {} columns", header.size(), columns.size()));
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c].size() != rows)
      throw std::invalid_argument(fmt::format("format_csv: column '{}' has {} values, expected {}",
                                              header[c], columns[c].size(), rows));
    if (header[c].find_first_of(",\n\r") != std::string::npos)
      throw std::invalid_argument(
          fmt::format("format_csv: column name '{}' contains a separator", header[c]));
  }
  fmt::memory_buffer out;
  for (std::size_t c = 0; c < header.size(); ++c)
    fmt::format_to(std::back_inserter(out), "{}{}", c ? "," : "", header[c]);
  out.push_back('\n');
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c)
      fmt::format_to(std::back_inserter(out), "{}{:.17g}", c ? "," : "", columns[c][r]);
    out.push_back('\n');
  }
  return fmt::to_string(out);
}

}  // namespace arenite::io
