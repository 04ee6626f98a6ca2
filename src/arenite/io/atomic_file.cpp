// io/atomic_file.cpp — write-to-temp, fsync, rename (see atomic_file.hpp for the promise).
#include "arenite/io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace arenite::io {

namespace fs = std::filesystem;

namespace {

fs::path temp_name(const fs::path& file) {
  fs::path t = file;
  t += fmt::format(".tmp.{}", static_cast<long>(::getpid()));
  return t;
}

[[noreturn]] void fail(const std::string& what, const fs::path& p, int err) {
  throw std::runtime_error(fmt::format("{} '{}': {}", what, p.string(), std::strerror(err)));
}

/// fsync of a file by path (any descriptor of the file flushes its data).
void fsync_path(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) {
    if (directory) return;  // best effort for the directory entry
    fail("cannot open for fsync", p, errno);
  }
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && !directory) fail("fsync failed for", p, err);
}

void rename_over(const fs::path& from, const fs::path& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) {
    const int err = errno;
    ::unlink(from.c_str());
    throw std::runtime_error(fmt::format("cannot rename '{}' to '{}': {}", from.string(),
                                         to.string(), std::strerror(err)));
  }
  const fs::path dir = to.has_parent_path() ? to.parent_path() : fs::path(".");
  fsync_path(dir, true);
}

}  // namespace

void write_file_atomic(const fs::path& file, std::string_view content) {
  const fs::path temp = temp_name(file);
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("cannot create", temp, errno);
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(temp.c_str());
      fail("cannot write", temp, err);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    fail("fsync failed for", temp, err);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    fail("cannot close", temp, err);
  }
  rename_over(temp, file);
}

AtomicFile::AtomicFile(fs::path file, bool binary)
    : file_(std::move(file)), temp_(temp_name(file_)) {
  out_.open(temp_,
            std::ios::out | std::ios::trunc | (binary ? std::ios::binary : std::ios::openmode{}));
  if (!out_) fail("cannot create", temp_, errno);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(temp_, ec);
}

void AtomicFile::commit() {
  if (committed_) throw std::logic_error("AtomicFile::commit called twice for " + file_.string());
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) {
    std::error_code ec;
    fs::remove(temp_, ec);
    throw std::runtime_error(fmt::format("cannot write '{}'", temp_.string()));
  }
  try {
    fsync_path(temp_, false);
  } catch (...) {
    std::error_code ec;
    fs::remove(temp_, ec);
    throw;
  }
  rename_over(temp_, file_);
  committed_ = true;
}

// ---------------------------------------------------------------------------------------

namespace {
std::string csv_line(const std::vector<std::string>& names) {
  std::string line;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].find_first_of(",\n\r") != std::string::npos)
      throw std::invalid_argument("AppendingCsv: column name '" + names[i] +
                                  "' contains a separator");
    line += (i ? "," : "") + names[i];
  }
  return line + "\n";
}
}  // namespace

AppendingCsv::AppendingCsv(fs::path file, std::vector<std::string> header, bool resume,
                           std::size_t keep_rows)
    : file_(std::move(file)), columns_(header.size()) {
  const std::string header_line = csv_line(header);
  std::error_code ec;
  if (resume && fs::exists(file_, ec)) {
    std::ifstream in(file_, std::ios::binary);
    if (!in) fail("cannot open to resume", file_, errno);
    std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    const bool partial_header =
        content.size() < header_line.size() && header_line.compare(0, content.size(), content) == 0;
    if (partial_header && keep_rows == 0) content.clear();  // killed while writing the header
    if (content.empty()) {
      out_.open(file_, std::ios::out | std::ios::trunc | std::ios::binary);
      if (!out_) fail("cannot create", file_, errno);
      out_ << header_line;
      out_.flush();
      if (!out_) fail("cannot write", file_, errno);
      return;
    }
    if (content.compare(0, header_line.size(), header_line) != 0)
      throw std::runtime_error(fmt::format("cannot resume '{}': its header is not '{}'",
                                           file_.string(),
                                           header_line.substr(0, header_line.size() - 1)));
    // Keep the header and the first keep_rows complete lines; drop anything after,
    // including a partial last line written when the run was killed.
    std::size_t end = header_line.size();
    std::size_t kept = 0;
    while (kept < keep_rows) {
      const auto nl = content.find('\n', end);
      if (nl == std::string::npos) break;
      end = nl + 1;
      ++kept;
    }
    if (kept < keep_rows)
      throw std::runtime_error(
          fmt::format("cannot resume '{}': it has {} complete data rows, the checkpoint expects {}",
                      file_.string(), kept, keep_rows));
    if (end != content.size()) {
      fs::resize_file(file_, end, ec);
      if (ec)
        throw std::runtime_error(
            fmt::format("cannot truncate '{}': {}", file_.string(), ec.message()));
    }
    rows_ = kept;
    out_.open(file_, std::ios::out | std::ios::app | std::ios::binary);
    if (!out_) fail("cannot open for appending", file_, errno);
    return;
  }
  out_.open(file_, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!out_) fail("cannot create", file_, errno);
  out_ << header_line;
  out_.flush();
  if (!out_) fail("cannot write", file_, errno);
}

namespace {
void append_row_text(fmt::memory_buffer& line, const std::vector<double>& row) {
  for (std::size_t i = 0; i < row.size(); ++i)
    fmt::format_to(std::back_inserter(line), "{}{:.17g}", i ? "," : "", row[i]);
  line.push_back('\n');
}
}  // namespace

std::string AppendingCsv::restore(const fs::path& file, const std::vector<std::string>& header,
                                  const std::vector<std::vector<double>>& rows) {
  fmt::memory_buffer want;
  const std::string header_line = csv_line(header);
  want.append(header_line.data(), header_line.data() + header_line.size());
  for (const auto& r : rows) {
    if (r.size() != header.size())
      throw std::invalid_argument(fmt::format("AppendingCsv '{}': row of {} values, header has {}",
                                              file.string(), r.size(), header.size()));
    append_row_text(want, r);
  }
  std::string problem;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    problem = "it was missing";
  } else {
    std::ifstream in(file, std::ios::binary);
    std::string have(want.size(), '\0');
    in.read(have.data(), static_cast<std::streamsize>(have.size()));
    have.resize(static_cast<std::size_t>(in.gcount()));
    if (have.size() < want.size())
      problem = fmt::format("it was {} bytes long, the checkpoint's rows make {}", have.size(),
                            want.size());
    else if (have.compare(0, want.size(), want.data(), want.size()) != 0)
      problem = "its rows differ from the checkpoint's";
  }
  if (!problem.empty()) write_file_atomic(file, std::string_view(want.data(), want.size()));
  return problem;
}

void AppendingCsv::append(const std::vector<double>& row) {
  if (row.size() != columns_)
    throw std::invalid_argument(fmt::format("AppendingCsv '{}': row of {} values, header has {}",
                                            file_.string(), row.size(), columns_));
  fmt::memory_buffer line;
  append_row_text(line, row);
  out_.write(line.data(), static_cast<std::streamsize>(line.size()));
  out_.flush();
  if (!out_) fail("cannot append to", file_, errno);
  ++rows_;
}

}  // namespace arenite::io
