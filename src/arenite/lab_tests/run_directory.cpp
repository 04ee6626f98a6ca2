// lab_tests/run_directory.cpp — see run_directory.hpp.
#include "arenite/lab_tests/run_directory.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <array>
#include <string_view>
#include <system_error>

#include "arenite/io/errors.hpp"

namespace arenite::lab_tests {
namespace fs = std::filesystem;

namespace {
/// Every file or folder `arenite run` (compression or V-notch) writes into its directory.
constexpr std::array<std::string_view, 7> kRunOutputs{
    "summary.json", "curve.csv", "cracks.csv", "checkpoints", "vtk", "plots", "psa"};
}  // namespace

std::vector<std::string> run_files_in(const fs::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto name : kRunOutputs) {
    const fs::path p = dir / name;
    if (fs::exists(fs::symlink_status(p, ec)))
      found.push_back(std::string(name) + (fs::is_directory(p, ec) ? "/" : ""));
  }
  return found;
}

void claim_run_directory(const fs::path& dir, bool overwrite) {
  const auto found = run_files_in(dir);
  if (found.empty()) return;
  if (!overwrite)
    throw InputError(fmt::format(
        "--out {} already holds a run ({}): continue it with `arenite resume {}`, replace it "
        "with --overwrite (its files are removed first), or choose another --out",
        dir.string(), fmt::join(found, ", "), dir.string()));
  for (const auto name : kRunOutputs) {
    std::error_code ec;
    fs::remove_all(dir / name, ec);
    if (ec)
      throw InputError(
          fmt::format("--overwrite: cannot remove '{}': {}", (dir / name).string(), ec.message()));
  }
}

}  // namespace arenite::lab_tests
