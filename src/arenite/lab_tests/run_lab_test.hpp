// lab_tests/run_lab_test.hpp — one virtual lab test end to end, as `arenite run` does it:
// validated configuration → specimen → UCS or triaxial test → outputs.
//
// Promise: parse_run_config validates the whole configuration ([material], [sample],
// [engine], [test], [output]; `--set section.key=value` overrides through the same
// validation) and throws io::ConfigError / InputError (exit 2) before anything is written.
// run_lab_test then writes into the output directory:
//   curve.csv      one row per record (measure::curve_columns()), appended during the run
//                  (always a valid CSV prefix);
//   cracks.csv     every micro-crack: time, step, position, normal, mode, stresses, radius;
//   summary.json   results (ISRM reduction of the simulated curve, failure plane, cracks),
//                  specimen, numerics (time step, steps, loading rate, inertial number),
//                  performance (wall time, particle-steps/s, threads), the effective config;
//   vtk/           grains_NNNN.vtu (velocity, displacement, Love–Weber stress), bonds_NNNN.vtu
//                  (intact flag), cracks_NNNN.vtu, walls_NNNN.vtu and one .pvd per kind;
//   plots/         stress_strain.png, strains_vs_stress.png, deviator.png, cracks.png,
//                  velocity_section.png, displacement_section.png (gnuplot; skipped with
//                  a note in summary.json when gnuplot is missing);
// and prints a progress line (strain, stress, cracks, steps/s, time left) to stderr.
// A user's lab curve (CSV: axial_stress_mpa, axial_strain, lateral_strain) is reduced by
// the same ISRM call and overlaid in the plots.
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arenite/engine/simulation.hpp"
#include "arenite/io/checkpoint.hpp"
#include "arenite/io/config.hpp"
#include "arenite/lab_tests/compression_test.hpp"
#include "arenite/lab_tests/run_state.hpp"
#include "arenite/sample/sample_config.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::lab_tests {

/// [test] and [output] sections.
io::SectionSpec test_schema();
io::SectionSpec output_schema();
/// [sample]: packing ("random": the specimen builder, "lattice": the development
/// cylinder), grains, diameter_mm, height_mm, seed, the V-notch block keys, and the
/// builder's structure keys (targets, tolerances, clump growth; sample/sample_config.hpp).
io::SectionSpec run_sample_schema();
/// The whole run schema: material + sample + engine + test + output.
io::Schema run_schema();

struct OutputOptions {
  bool vtk = true;
  double vtk_every_axial_strain = 0.002;
  bool plots = true;
  double section_half_thickness_diameters = 0.5;
  std::string progress = "auto";  ///< auto | on | off
  bool checkpoints = true;
  std::uint64_t checkpoint_every_steps = 0;  ///< 0 = about five during the expected loading
  double checkpoint_every_minutes = 15.0;    ///< 0 = off
  std::size_t checkpoints_kept = 3;
};

struct VNotchInputs;  // lab_tests/vnotch_test.hpp

struct RunInputs {
  std::filesystem::path config_file;
  std::filesystem::path config_base_dir;  ///< relative paths in the config are relative to this
  nlohmann::json config_json;             ///< effective configuration, for the summary
  std::string config_toml;  ///< the same as TOML (exact round trip), stored in checkpoints
  model::Material material;
  engine::EngineOptions engine;
  CompressionTestOptions test;
  OutputOptions output;
  std::size_t sample_grains = 0;
  double sample_diameter_m = 0.038, sample_height_m = 0.090;
  std::uint64_t sample_seed = 42;
  std::string sample_packing = "random";       ///< "random" (the builder) or "lattice"
  sample::SampleOptions builder;               ///< the builder's options (packing = "random")
  std::string specimen_dir;                    ///< load this saved specimen instead of building one
  std::string lab_curve;                       ///< user's lab curve CSV ("" = none)
  std::shared_ptr<const VNotchInputs> vnotch;  ///< set when test.type = "vnotch"
};

RunInputs parse_run_config(const std::filesystem::path& file,
                           const std::vector<std::string>& overrides);
/// The same from the effective TOML a checkpoint stores; `source_name` stands in for the
/// file in messages, relative paths resolve against `base_dir`.
RunInputs parse_run_config_text(const std::string& toml_text, const std::string& source_name,
                                const std::filesystem::path& config_file,
                                const std::filesystem::path& base_dir,
                                const std::vector<std::string>& overrides = {});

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

/// Builds or loads the specimen the inputs ask for.
sample::Specimen make_specimen(const RunInputs& in);
/// The builder's random packing for `options`, with its progress on stderr ("[sample] ...").
sample::Specimen build_random_specimen(const sample::SampleOptions& options,
                                       const model::Material& material);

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
