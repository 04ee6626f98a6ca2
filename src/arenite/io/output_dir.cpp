// io/output_dir.cpp — see output_dir.hpp.
#include "arenite/io/output_dir.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <system_error>

#include "arenite/io/errors.hpp"

namespace arenite::io {
namespace fs = std::filesystem;

void check_output_dir(const fs::path& path, const std::string& option) {
  if (path.empty())
    throw InputError(fmt::format("{} is empty: give the directory to write into", option));
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st))
      throw InputError(
          fmt::format("{} {}: exists and is not a directory (choose a directory to write into)",
                      option, path.string()));
    if (access(path.c_str(), W_OK | X_OK) != 0)
      throw InputError(fmt::format("{} {}: cannot write into this directory: {}", option,
                                   path.string(), std::strerror(errno)));
    return;
  }
  fs::path up = fs::absolute(path, ec).parent_path();
  while (!up.empty() && !fs::exists(up, ec) && up != up.root_path()) up = up.parent_path();
  if (!fs::is_directory(up, ec))
    throw InputError(fmt::format("{} {}: cannot be created: '{}' is not a directory", option,
                                 path.string(), up.string()));
  if (access(up.c_str(), W_OK | X_OK) != 0)
    throw InputError(fmt::format("{} {}: cannot be created in '{}': {}", option, path.string(),
                                 up.string(), std::strerror(errno)));
}

DirectoryLock::DirectoryLock(const fs::path& dir, const std::string& command)
    : dir_(dir), file_(dir / kFileName) {
  std::error_code ec;
  if (!fs::exists(dir_, ec)) {
    fs::create_directories(dir_, ec);
    if (ec)
      throw InputError(
          fmt::format("cannot create the directory '{}': {}", dir_.string(), ec.message()));
    created_dir_ = true;
  }
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw InputError(fmt::format("cannot create the lock file '{}': {}", file_.string(),
                                   std::strerror(errno)));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char buf[256] = {};
      const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
      close(fd);
      if (err != EWOULDBLOCK)
        throw InputError(fmt::format("cannot lock '{}': {}", file_.string(), std::strerror(err)));
      std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
      throw InputError(fmt::format(
          "'{}' is in use by another arenite process ({}): two processes writing one run "
          "directory would mix their files; wait for it to end, or choose another directory",
          dir_.string(), holder.empty() ? std::string("pid unknown") : holder));
    }
    // The file may have been removed (and a new one locked) between open and flock by a
    // holder that was ending: then this lock guards nothing, try again.
    struct stat a {
    }, b{};
    if (fstat(fd, &a) == 0 && stat(file_.c_str(), &b) == 0 && a.st_ino == b.st_ino &&
        a.st_dev == b.st_dev) {
      fd_ = fd;
      break;
    }
    close(fd);
  }
  if (fd_ < 0) throw InputError(fmt::format("cannot lock '{}'", file_.string()));
  const std::time_t now = std::time(nullptr);
  char when[32] = {};
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
  const std::string text = fmt::format("pid {}, arenite {}, since {}\n", getpid(), command, when);
  if (ftruncate(fd_, 0) != 0 || pwrite(fd_, text.data(), text.size(), 0) < 0) {
    // the lock holds without its note; only the message of a refused second process suffers
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) {
    unlink(file_.c_str());  // before close: nobody can lock the old file and think it is theirs
    close(fd_);
  }
  std::error_code ec;
  if (created_dir_ && fs::is_empty(dir_, ec) && !ec) fs::remove(dir_, ec);
}

}  // namespace arenite::io
