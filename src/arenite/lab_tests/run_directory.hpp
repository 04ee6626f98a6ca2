// lab_tests/run_directory.hpp — what a run directory holds, so that a new run never mixes
// its files with an old one's.
//
// Promise: run_files_in(dir) lists the run outputs present in `dir` (summary.json,
// curve.csv, cracks.csv, checkpoints/, vtk/, plots/, psa/), nothing else (a user's own
// files and the lock file are not a run). claim_run_directory(dir, overwrite) throws
// InputError (exit 2) when `dir` already holds a run and `overwrite` is false (the message
// names the files and the two ways on: `arenite resume DIR` or `--overwrite`); with
// `overwrite` it removes exactly those outputs, nothing else. Call it while holding the
// directory's io::DirectoryLock.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace arenite::lab_tests {

std::vector<std::string> run_files_in(const std::filesystem::path& dir);

void claim_run_directory(const std::filesystem::path& dir, bool overwrite);

}  // namespace arenite::lab_tests
