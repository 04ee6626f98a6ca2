// tests/support/cli_scratch.hpp — helpers of the test suites that drive the `arenite`
// binary: one scratch folder per test process under the system temp folder, removed when
// the process ends with every test passed (kept after a failure, for inspection); a shell
// command's exit status; a whole file as text.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <system_error>

namespace arenite::testing_support {

/// `<temp>/<prefix><pid>`, created on first use; one folder per prefix (two suites of one
/// test executable keep their own).
inline std::filesystem::path process_scratch_dir(const std::string& prefix) {
  struct Scratches {
    std::map<std::string, std::filesystem::path> dirs;
    ~Scratches() {
      // runs at exit, before GoogleTest's own singleton goes (it was made first)
      if (!::testing::UnitTest::GetInstance()->Passed()) return;
      for (const auto& [name, dir] : dirs) {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
      }
    }
  };
  static Scratches scratches;
  const auto& dir = scratches.dirs
                        .try_emplace(prefix, std::filesystem::temp_directory_path() /
                                                 (prefix + std::to_string(::getpid())))
                        .first->second;
  std::filesystem::create_directories(dir);
  return dir;
}

/// The exit status of `sh -c cmd`, or −1 if it did not exit normally.
inline int run_shell(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace arenite::testing_support
