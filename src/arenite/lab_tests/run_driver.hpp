// lab_tests/run_driver.hpp — the one generic run driver: any registered lab test
// (lab_test.hpp) end to end, as `arenite run` and `arenite resume` do it.
//
// Promise: run_lab_test writes into the output directory, for every test alike:
//   curve.csv      one row per record (the test's curve_columns()), appended during the run
//                  (always a valid CSV prefix; rebuilt from the checkpoint on resume);
//   cracks.csv     every micro-crack: time since loading began, step, position, normal,
//                  mode, stresses, radius, whether it broke during the loading;
//   summary.json   test, results, specimen, numerics (from the test's summarize, plus the
//                  counts, the time step and the steps), performance (wall time,
//                  particle-steps/s, threads), outputs, notes, the effective config;
//   vtk/           grains_NNNN.vtu (velocity, displacement, Love–Weber stress), bonds_NNNN.vtu
//                  (intact flag), cracks_NNNN.vtu, walls_NNNN.vtu and one .pvd per kind,
//                  a frame every output.vtk_every_axial_strain of the test's loading measure;
//   plots/, ...    whatever the test's summarize draws and writes;
//   checkpoints/   every output.checkpoint_every_steps steps, every
//                  output.checkpoint_every_minutes, on SIGINT/SIGTERM (then InterruptedError)
//                  and at the end;
// and prints a progress line (the test's text, steps/s) to stderr.
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arenite/io/checkpoint.hpp"
#include "arenite/lab_tests/run_config.hpp"
#include "arenite/lab_tests/run_state.hpp"

namespace arenite::lab_tests {

struct RunOptions {
  std::filesystem::path out_dir;
  int threads = 1;
  std::string label;  ///< shown in the progress line
  /// A specimen already built (reproduce builds once and reuses it); else RunInputs decide.
  std::shared_ptr<const sample::Specimen> specimen;
  /// Run even when the resource guard (resource_guard.hpp) says the machine is too small.
  bool force = false;
  /// The output directory may hold a previous run: its files are removed first
  /// (run_directory.hpp); without it such a directory is refused (exit 2).
  bool overwrite = false;
  /// The caller holds the io::DirectoryLock of out_dir already (`arenite run` takes it
  /// before it reads the configuration, so that a second process is refused at once).
  bool out_dir_locked = false;
};

/// Runs the test, writes the outputs, returns summary.json's content. The output directory
/// is checked first (io::check_output_dir), locked for the run's lifetime (a second process
/// on it is refused, io::DirectoryLock) and must not hold another run unless
/// options.overwrite (run_directory.hpp). Checkpoints go to
/// DIR/checkpoints/ (every output.checkpoint_every_steps steps, every
/// output.checkpoint_every_minutes, on SIGINT/SIGTERM — then InterruptedError — and at the
/// end). On InstabilityError the message names the last good checkpoint.
nlohmann::json run_lab_test(const RunInputs& in, const RunOptions& options);

/// The newest valid checkpoint of a run directory and what it says about the run.
struct ResumePoint {
  std::filesystem::path file;
  io::Checkpoint checkpoint;
  std::string skipped;  ///< newer checkpoints that did not verify, one line each
  std::filesystem::path config_file, base_dir;
  int threads = 1;
  std::string label;
  std::uint64_t step = 0;
};
/// InputError when the directory has no valid checkpoint (naming each rejected file).
ResumePoint find_resume_point(const std::filesystem::path& run_dir);

/// Continues the run in `run_dir` (locked as run_lab_test locks it) from its newest valid
/// checkpoint (threads 0 = as before)
/// to the end, writing the same outputs as the uninterrupted run; returns the summary.
/// Everything but summary.performance is bitwise identical to the uninterrupted run's.
nlohmann::json resume_lab_test(const std::filesystem::path& run_dir, int threads);

}  // namespace arenite::lab_tests
