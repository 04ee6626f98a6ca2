// io/atomic_file.hpp — outputs that are never half-written.
//
// Promise: write_file_atomic and AtomicFile write to "NAME.tmp.<pid>" in the same
// directory, flush and fsync it, then rename it over NAME, so a reader (or a killed run)
// sees either the old complete file or the new complete file, never a partial one. An
// AtomicFile destroyed without commit() removes its temporary file. AppendingCsv is for
// time series written during a run: every row is flushed as a whole line, so what is on
// disk is always a valid CSV prefix.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace arenite::io {

void write_file_atomic(const std::filesystem::path& file, std::string_view content);

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path file, bool binary = false);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  /// Flush, fsync, rename. Throws std::runtime_error on any I/O failure.
  void commit();

 private:
  std::filesystem::path file_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

class AppendingCsv {
 public:
  /// Creates (truncates) the file and writes the header line. With `resume`, keeps an
  /// existing file, drops any trailing partial line, and keeps only the first
  /// `keep_rows` data rows (rows written after the checkpoint being resumed).
  AppendingCsv(std::filesystem::path file, std::vector<std::string> header, bool resume = false,
               std::size_t keep_rows = 0);
  /// Makes `file` begin with the header and exactly these rows (formatted as append()
  /// writes them): an existing file that does is left alone (rows after them stay, for the
  /// resuming constructor to drop), one that is missing, shorter or different is rewritten
  /// atomically. Returns what was wrong ("" when nothing): a resumed run rebuilds its curve
  /// from the checkpoint this way, so a lost or damaged curve.csv cannot splice.
  static std::string restore(const std::filesystem::path& file,
                             const std::vector<std::string>& header,
                             const std::vector<std::vector<double>>& rows);
  void append(const std::vector<double>& row);
  std::size_t rows() const { return rows_; }
  const std::filesystem::path& path() const { return file_; }

 private:
  std::filesystem::path file_;
  std::ofstream out_;
  std::size_t columns_ = 0;
  std::size_t rows_ = 0;
};

}  // namespace arenite::io
