// report/gnuplot.cpp — PNG plots through gnuplot (see gnuplot.hpp for the promise).
//
// The script (terminal, output, inline data blocks, body) goes to a private temp file and
// gnuplot runs on it via posix_spawnp, with stdin/stdout on /dev/null and stderr captured
// through a pipe. The PNG is written to "NAME.tmp.<pid>" beside the target, checked for
// the PNG signature, fsynced and renamed; on any failure both temp files are removed.
#include "arenite/report/gnuplot.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>
#include <system_error>

extern char** environ;

namespace arenite::report {

namespace fs = std::filesystem;

namespace {

/// Removes a file when it goes out of scope, unless released.
class TempGuard {
 public:
  explicit TempGuard(fs::path p) : path_(std::move(p)) {}
  ~TempGuard() {
    if (!path_.empty()) {
      std::error_code ec;
      fs::remove(path_, ec);
    }
  }
  TempGuard(const TempGuard&) = delete;
  TempGuard& operator=(const TempGuard&) = delete;
  const fs::path& path() const { return path_; }
  void release() { path_.clear(); }

 private:
  fs::path path_;
};

/// Writes `script` to a fresh private file in the system temp directory.
fs::path write_script(const std::string& script) {
  std::string name =
      (fs::temp_directory_path() / fmt::format("arenite-gnuplot-{}-XXXXXX", ::getpid())).string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0)
    throw std::runtime_error(
        fmt::format("cannot create a gnuplot script file '{}': {}", name, std::strerror(errno)));
  std::size_t done = 0;
  while (done < script.size()) {
    const ssize_t n = ::write(fd, script.data() + done, script.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(name.c_str());
      throw std::runtime_error(
          fmt::format("cannot write the gnuplot script '{}': {}", name, std::strerror(err)));
    }
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return name;
}

struct GnuplotRun {
  int exit_code = -1;  ///< -1 when killed by a signal
  std::string stderr_text;
};

/// Runs `gnuplot SCRIPT` and captures its stderr. Throws when it cannot be started.
GnuplotRun run_gnuplot(const fs::path& script) {
  int pipefd[2];
  if (::pipe2(pipefd, O_CLOEXEC) != 0)
    throw std::runtime_error(
        fmt::format("cannot create a pipe for gnuplot: {}", std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipefd[1], 2);
  std::string arg0 = "gnuplot";
  std::string arg1 = script.string();
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipefd[1]);
  if (rc != 0) {
    ::close(pipefd[0]);
    throw std::runtime_error(fmt::format(
        "cannot run gnuplot: {} (install the gnuplot-nox package for plots)", std::strerror(rc)));
  }
  GnuplotRun result;
  char buf[4096];
  while (true) {
    const ssize_t n = ::read(pipefd[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    result.stderr_text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(pipefd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw std::runtime_error(fmt::format("waiting for gnuplot failed: {}", std::strerror(errno)));
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

bool has_png_signature(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8) == 0;
}

void fsync_file(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

/// "W,H" with 1-5 digits each (spaces allowed around the numbers).
bool is_pixel_size(std::string_view s) {
  int numbers = 0;
  std::size_t i = 0;
  const auto skip_spaces = [&] {
    while (i < s.size() && s[i] == ' ') ++i;
  };
  for (; numbers < 2; ++numbers) {
    skip_spaces();
    const std::size_t start = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    if (i == start || i - start > 5) return false;
    skip_spaces();
    if (numbers == 0) {
      if (i >= s.size() || s[i] != ',') return false;
      ++i;
    }
  }
  return i == s.size();
}

bool is_identifier(std::string_view s) {
  if (s.empty() || (s[0] >= '0' && s[0] <= '9')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

}  // namespace

std::string gnuplot_quote(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '\\':
        out += "\\\\";
        break;
      case '"':
        out += "\\\"";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void render_png(const fs::path& png, const std::vector<DataBlock>& data, const std::string& body,
                const std::string& size) {
  if (!is_pixel_size(size))
    throw std::invalid_argument(
        fmt::format("render_png: size '{}' is not WIDTH,HEIGHT in pixels", size));
  for (const auto& block : data) {
    if (!is_identifier(block.name))
      throw std::invalid_argument(
          fmt::format("render_png: data block name '{}' is not an identifier", block.name));
    for (const auto& col : block.columns)
      if (col.size() != block.columns.front().size())
        throw std::invalid_argument(
            fmt::format("render_png: data block ${} has columns of different lengths", block.name));
  }

  fs::path temp_png = png;
  temp_png += fmt::format(".tmp.{}", static_cast<long>(::getpid()));

  fmt::memory_buffer script;
  auto out = std::back_inserter(script);
  fmt::format_to(out, "set terminal pngcairo size {} enhanced font \"Sans,10\"\n", size);
  fmt::format_to(out, "set output \"{}\"\n", gnuplot_quote(temp_png.string()));
  for (const auto& block : data) {
    fmt::format_to(out, "${} << EOD\n", block.name);
    const std::size_t rows = block.columns.empty() ? 0 : block.columns.front().size();
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t c = 0; c < block.columns.size(); ++c) {
        const double v = block.columns[c][r];
        if (c) script.push_back(' ');
        if (std::isfinite(v))
          fmt::format_to(out, "{:.10g}", v);
        else
          fmt::format_to(out, "NaN");
      }
      script.push_back('\n');
    }
    fmt::format_to(out, "EOD\n");
  }
  fmt::format_to(out, "{}\nunset output\n", body);

  TempGuard script_file(write_script(fmt::to_string(script)));
  TempGuard temp_guard(temp_png);
  const GnuplotRun run = run_gnuplot(script_file.path());
  const std::string err = trimmed(run.stderr_text);
  if (run.exit_code != 0)
    throw std::runtime_error(fmt::format("gnuplot failed ({}) drawing '{}':\n{}",
                                         run.exit_code < 0
                                             ? std::string("killed by a signal")
                                             : fmt::format("exit code {}", run.exit_code),
                                         png.string(), err.empty() ? "(no message)" : err));
  std::error_code ec;
  if (!fs::exists(temp_png, ec) || !has_png_signature(temp_png))
    throw std::runtime_error(fmt::format("gnuplot wrote no PNG for '{}'{}{}", png.string(),
                                         err.empty() ? "" : ":\n", err));
  fsync_file(temp_png);
  fs::rename(temp_png, png, ec);
  if (ec)
    throw std::runtime_error(fmt::format("cannot rename '{}' to '{}': {}", temp_png.string(),
                                         png.string(), ec.message()));
  temp_guard.release();
}

bool gnuplot_available() {
  static const bool available = [] {
    try {
      TempGuard script(write_script("set terminal pngcairo\n"));
      const GnuplotRun run = run_gnuplot(script.path());
      return run.exit_code == 0;
    } catch (const std::exception&) {
      return false;
    }
  }();
  return available;
}

}  // namespace arenite::report
