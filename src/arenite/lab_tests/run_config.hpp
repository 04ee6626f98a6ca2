// lab_tests/run_config.hpp — the configuration of `arenite run`: its schema and the
// validated inputs of one run, whatever the lab test.
//
// Promise: run_schema() is [material], [sample], [sample.clump_mix], [engine], [test] and
// [output]; [test] and [sample] hold the keys of every registered lab test
// (lab_test.hpp). parse_run_config validates the whole configuration (`--set
// section.key=value` overrides through the same validation), looks `test.type` up in the
// registry and lets that test parse its options; bad input throws io::ConfigError /
// InputError (exit 2) before anything is written.
#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arenite/engine/engine_config.hpp"
#include "arenite/io/config.hpp"
#include "arenite/lab_tests/lab_test.hpp"
#include "arenite/model/material.hpp"
#include "arenite/sample/sample_config.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::lab_tests {

/// [test] (type, specimen_dir, lab_curve and every registered test's keys) and [output].
io::SectionSpec test_schema();
io::SectionSpec output_schema();
/// [sample]: packing ("random": the specimen builder, "lattice": the test's development
/// specimen), grains, diameter_mm, height_mm, seed, the registered tests' sample keys (the
/// V-notch block), and the builder's structure keys (sample/sample_config.hpp).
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

struct RunInputs {
  std::filesystem::path config_file;
  std::filesystem::path config_base_dir;  ///< relative paths in the config are relative to this
  nlohmann::json config_json;             ///< effective configuration, for the summary
  std::string config_toml;  ///< the same as TOML (exact round trip), stored in checkpoints
  model::Material material;
  engine::EngineOptions engine;
  OutputOptions output;
  std::size_t sample_grains = 0;
  double sample_diameter_m = 0.038, sample_height_m = 0.090;
  std::uint64_t sample_seed = sample::kDefaultSeed;
  std::string sample_packing = "random";  ///< "random" (the builder) or "lattice"
  sample::SampleOptions builder;          ///< the builder's options (packing = "random")
  std::string specimen_dir;               ///< load this saved specimen instead of building one
  std::string lab_curve;                  ///< user's lab curve CSV ("" = none)
  std::string test_type;                  ///< test.type, a registered word (lab_test.hpp)
  /// The parsed test (options, no state yet); the driver runs a clone of it.
  std::shared_ptr<const LabTest> lab_test;
};

RunInputs parse_run_config(const std::filesystem::path& file,
                           const std::vector<std::string>& overrides);
/// The same from the effective TOML a checkpoint stores; `source_name` stands in for the
/// file in messages, relative paths resolve against `base_dir`.
RunInputs parse_run_config_text(const std::string& toml_text, const std::string& source_name,
                                const std::filesystem::path& config_file,
                                const std::filesystem::path& base_dir,
                                const std::vector<std::string>& overrides = {});

/// The specimen the inputs ask for (the test decides: lab_test->make_specimen).
sample::Specimen make_specimen(const RunInputs& in);
/// The builder's random packing for `options`, with its progress on stderr ("[sample] ...").
sample::Specimen build_random_specimen(const sample::SampleOptions& options,
                                       const model::Material& material);

}  // namespace arenite::lab_tests
