// io/output_dir.hpp — an output directory checked before any work, and one owner at a time.
//
// Promise: check_output_dir(path, option) throws InputError (exit 2) when `path` is empty,
// exists and is not a directory (a file, /dev/null), or would be created under something
// that is not a writable directory (a file, a read-only file system, no permission); it
// creates nothing. DirectoryLock(path, command) creates the directory when missing and
// holds an exclusive flock(2) on DIR/.arenite.lock for its lifetime; a second process is
// refused with InputError naming the holder (pid and command, from the lock file). The
// kernel releases the lock when the holder dies, however it dies (SIGKILL included), so a
// stale lock file never blocks anyone. The destructor removes the lock file, and the
// directory too when this lock created it and it is still empty (a run refused after
// locking leaves nothing behind).
#pragma once

#include <filesystem>
#include <string>

namespace arenite::io {

/// InputError unless `path` is a directory, or a name a directory can be created under.
/// `option` names the culprit in the message ("--out").
void check_output_dir(const std::filesystem::path& path, const std::string& option);

class DirectoryLock {
 public:
  /// The lock file's name inside the directory (not an output: run-directory checks skip it).
  static constexpr const char* kFileName = ".arenite.lock";

  DirectoryLock(const std::filesystem::path& dir, const std::string& command);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  std::filesystem::path dir_, file_;
  int fd_ = -1;
  bool created_dir_ = false;
};

}  // namespace arenite::io
