// io/input_file.cpp — see input_file.hpp.
#include "arenite/io/input_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "arenite/io/errors.hpp"

namespace arenite::io {
namespace fs = std::filesystem;

namespace {

std::string size_text(std::uintmax_t bytes) {
  if (bytes >= (std::uintmax_t{1} << 30)) return fmt::format("{:.1f} GB", bytes / 1073741824.0);
  if (bytes >= (std::uintmax_t{1} << 20)) return fmt::format("{:.0f} MB", bytes / 1048576.0);
  return fmt::format("{} bytes", bytes);
}

/// What is wrong with a file of this status, "" if nothing.
std::string stat_problem(const struct stat& st, std::uintmax_t max_bytes) {
  if (S_ISDIR(st.st_mode)) return "is a directory, not a file";
  if (!S_ISREG(st.st_mode)) return "is not a regular file (a device, FIFO or socket)";
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes)
    return fmt::format("is {}, more than the {} an input of this kind may be", size_text(size),
                       size_text(max_bytes));
  return {};
}

}  // namespace

std::string input_file_problem(const fs::path& path, std::uintmax_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return errno == ENOENT ? "does not exist"
                           : fmt::format("cannot be read: {}", std::strerror(errno));
  return stat_problem(st, max_bytes);
}

std::string read_input_file(const fs::path& path, const std::string& what,
                            std::uintmax_t max_bytes) {
  const auto fail = [&](const std::string& why) {
    return InputError(fmt::format("{}: {} {}", path.string(), what, why));
  };
  // O_NONBLOCK: opening a FIFO without a writer would block; it is refused by its type below
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    throw fail(errno == ENOENT ? std::string("does not exist")
                               : fmt::format("cannot be opened: {}", std::strerror(errno)));
  struct stat st {};
  std::string why =
      fstat(fd, &st) != 0 ? std::string("cannot be read") : stat_problem(st, max_bytes);
  std::string data;
  if (why.empty()) {
    data.resize(static_cast<std::size_t>(st.st_size));
    std::size_t got = 0;
    while (got < data.size()) {
      const ssize_t n = ::read(fd, data.data() + got, data.size() - got);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        why = fmt::format("cannot be read: {}", std::strerror(errno));
        break;
      }
      if (n == 0) break;  // shrank meanwhile
      got += static_cast<std::size_t>(n);
    }
    data.resize(got);
  }
  ::close(fd);
  if (!why.empty()) throw fail(why);
  return data;
}

}  // namespace arenite::io
