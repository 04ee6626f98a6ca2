// commands/commands.hpp — the bodies of the `arenite` commands as functions, called by both
// front ends: the command line (cli/*_command.cpp parses the arguments into a request) and
// the Python module (python/, `arenite.run(...)` and friends). One body per command, so a
// run started from Python and the same run from the command line write byte-identical
// outputs (tests/python/test_commands.py).
//
// Promise: each function validates its whole input before anything is written (InputError
// naming file:line:column, io/errors.hpp), does exactly what its command does — the same
// files, the same lines on stdout and stderr — and returns what the command wrote as its
// summary: run/resume the content of summary.json, sample that of specimen.json, lab that
// of lab-summary.json, calibrate that of calibration.json with the exit code, reproduce the
// runs' summaries with the exit code. Errors are thrown (InputError, InstabilityError,
// InterruptedError, std::exception); the command line maps them to exit codes.
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace arenite::sample {
struct Specimen;
}

namespace arenite::commands {

/// `arenite run CONFIG --out DIR [--threads N] [--set k=v ...] [--specimen DIR]
/// [--lab-curve CSV] [--force] [--overwrite]`.
struct RunRequest {
  std::string config;
  std::string out;
  int threads = 1;
  std::vector<std::string> overrides;
  std::string specimen_dir;  ///< a saved specimen (arenite sample --out DIR)
  std::string lab_curve;
  bool force = false;
  bool overwrite = false;  ///< DIR may hold a previous run: remove its files first
  /// A specimen in memory (Python's Specimen) instead of the one the config asks for.
  std::shared_ptr<const sample::Specimen> specimen;
};
/// Runs the test and prints the headline; returns summary.json's content.
nlohmann::json run(const RunRequest& request);
/// `arenite resume DIR [--threads N]` (0: as the run had).
nlohmann::json resume(const std::string& dir, int threads);

/// `arenite sample CONFIG --out DIR [--set k=v ...] [--threads N] [--force]
/// [--no-skeleton-check]`.
struct SampleRequest {
  std::string config;
  std::string out_dir;
  std::vector<std::string> overrides;
  int threads = 0;
  bool force = false;
  bool skeleton_check = true;
};
/// Builds and saves the specimen; returns specimen.json's content.
nlohmann::json sample(const SampleRequest& request);

/// `arenite lab LAB.toml --out DIR [--set k=v ...]`; returns lab-summary.json's content.
struct LabRequest {
  std::string lab_file;
  std::string out_dir;
  std::vector<std::string> overrides;
};
nlohmann::json lab(const LabRequest& request);

/// What a command that can end without an error but not fully successfully returns.
struct CommandResult {
  int exit_code = 0;  ///< as the command line exits
  nlohmann::json summary;
};

/// `arenite calibrate CALIB.toml --out DIR [--set k=v ...]`. The runs are `arenite run`
/// processes of `executable`. Exit code 0 converged, 4 conflicting targets, 5 not
/// converged; summary = calibration.json.
struct CalibrateRequest {
  std::string file;
  std::string out;
  std::vector<std::string> overrides;
  std::filesystem::path executable;
};
CommandResult calibrate(const CalibrateRequest& request);

/// `arenite check CONFIG [--kind KIND] [--set k=v ...] [--print]`: InputError when invalid.
struct CheckRequest {
  std::string config;
  std::string kind = "auto";
  std::vector<std::string> overrides;
  bool print = false;
};
struct CheckResult {
  std::string kind;         ///< run, sample, lab, material or calibrate
  std::string description;  ///< the line `arenite check` prints after "valid — "
  std::string effective_toml;
};
CheckResult check(const CheckRequest& request);

/// `arenite reproduce [--quick] --out DIR [--jobs N] [--seeds N] [--grains N] [--specimen DIR]
/// [--set sample.k=v ...] [--lab-curve CSV]`: the two sets (as stated, calibrated). The runs
/// and the calibration's simulations are `arenite run` processes of `executable`. Exit code
/// 0 when the calibration converged and every run succeeded, else 1; summary = {"report":
/// path, "calibration": calibration.json, "as_stated": {run dir name: summary.json or null},
/// "calibrated": {...}} (run dir names ucs_K2.5, …, and <run>_seed<S> after the first seed).
struct ReproduceRequest {
  bool quick = false;
  std::string out;
  int jobs = 2;
  std::size_t grains = 0;  ///< 0: 1 000 with quick, 4 000 otherwise
  std::string lab_curve;
  std::string specimen;
  std::vector<std::string> overrides;
  std::filesystem::path executable;
  int seeds = 0;  ///< specimens (seeds S, S+1, …); 0: 1 with quick or a specimen, 3 otherwise
};
CommandResult reproduce(const ReproduceRequest& request);

}  // namespace arenite::commands
