// lab_tests/lab_test.hpp — the lab-test protocol: what one virtual lab test provides, and
// the registry keyed by `test.type` through which `arenite run` finds it.
//
// Promise: a lab test is a LabTestType row (its `test.type` word, its [test] and [sample]
// schema keys, and parse: validated config → a LabTest holding the options) and a LabTest
// (start, advance one control step, its state visited by the archive both ways, curve
// columns, progress text, summarize). The one generic driver (run_driver.hpp) does the
// rest for every test alike: progress line, checkpoints and bitwise resume, curve.csv,
// cracks.csv, VTK frames, summary.json. A test owns no file, no clock and no signal: all
// it computes depends on the Simulation and its own state, so a run resumed from a
// checkpoint writes the same bits as the run never stopped.
// Built-in tests are rows of lab_test_registry.cpp; ARENITE_LAB_TEST(row_fn) adds one from
// any other translation unit linked in (the test suite registers a test-only lab test so).
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "arenite/engine/simulation.hpp"
#include "arenite/io/binary_archive.hpp"
#include "arenite/io/config.hpp"
#include "arenite/math/vec.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::lab_tests {

struct RunInputs;  // run_config.hpp

/// What the driver does with a record the test makes: appends `row` to curve.csv and
/// writes a VTK frame when `loading_measure` (the test's own strain-like progress: axial
/// strain, indenter displacement over height) has passed the next frame's mark.
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void record(const engine::Simulation& sim, const std::vector<double>& row,
                      double loading_measure) = 0;
};

/// The facts about the specimen a test may need at its start.
struct SpecimenFacts {
  double porosity = 0.0;
  double coordination_number = 0.0;
  double radius_ratio = 0.0;
  const sample::SpecimenGeometry* geometry = nullptr;  ///< null on a lattice without one
};

/// What summarize() hands the driver for summary.json (the driver adds the specimen's
/// counts, numerics.timestep_s/steps, performance, outputs.curve/cracks/vtk and config).
struct LabTestReport {
  nlohmann::json test = nlohmann::json::object();      ///< summary.test (type, ...)
  nlohmann::json results = nlohmann::json::object();   ///< summary.results
  nlohmann::json specimen = nlohmann::json::object();  ///< added to summary.specimen
  nlohmann::json numerics = nlohmann::json::object();  ///< added to summary.numerics
  std::vector<std::string> notes;                      ///< summary.notes
  /// The headline results as one line for the terminal (summary.headline; `arenite run`
  /// and `resume` print it under the test's name and stop reason); "" for none.
  std::string headline;
  std::vector<std::string> plots;  ///< files under plots/ (relative)
  std::vector<std::string> files;  ///< other outputs (relative), if any
};

struct SummaryInputs {
  std::filesystem::path out_dir;
  bool plots = true;  ///< output.plots (gnuplot may still be missing: a note then)
  const RunInputs* run = nullptr;
};

/// `j[key]` formatted with `fmtspec` ("{:.2f}"), or "n/a" when absent or null: the
/// numbers of a headline.
inline std::string headline_number(const nlohmann::json& j, const char* key, const char* fmtspec) {
  if (!j.is_object() || !j.contains(key) || j[key].is_null()) return "n/a";
  return fmt::format(fmt::runtime(fmtspec), j[key].get<double>());
}

/// One running lab test: the options parse() read and the state start() and advance()
/// evolve. clone() copies the options with the state (the driver runs a copy of the parsed
/// prototype, so RunInputs stays const and reusable).
class LabTest {
 public:
  virtual ~LabTest() = default;
  virtual std::unique_ptr<LabTest> clone() const = 0;
  /// The registered word (test.type), as summary.json's test.type and the progress label.
  virtual std::string_view type() const = 0;
  /// One line for `arenite check`: "triaxial test at 15 MPa".
  virtual std::string describe() const = 0;

  /// The specimen the test loads: built, loaded from in.specimen_dir (InputError when its
  /// geometry is not the test's) or a lattice stand-in.
  virtual sample::Specimen make_specimen(const RunInputs& in) const = 0;
  /// Adds the test's walls to `sim`, takes any first step, records the first curve row
  /// when loading starts at once. Not called on resume. std::invalid_argument or
  /// InputError for impossible options.
  virtual void start(engine::Simulation& sim, const SpecimenFacts& specimen, RecordSink& sink) = 0;
  /// One control step of at most `step_budget` engine steps (the steps and records, hence
  /// the bits, must not depend on the budget); false once the test is done.
  virtual bool advance(engine::Simulation& sim, std::uint64_t step_budget, RecordSink& sink) = 0;
  /// The state, written and read by the same visitor (options come from the config).
  virtual void archive(io::ArchiveWriter& ar) = 0;
  virtual void archive(io::ArchiveReader& ar) = 0;
  /// After reading: InputError when the state does not fit the engine state.
  virtual void check_resumed(const engine::Simulation& sim, const std::string& source) const = 0;

  virtual std::vector<std::string> curve_columns() const = 0;
  /// Every row recorded so far (curve.csv is rebuilt from them on resume).
  virtual std::vector<std::vector<double>> curve_rows() const = 0;
  /// The progress line's text after the "[label] " prefix.
  virtual std::string progress(const engine::Simulation& sim, double steps_per_s) const = 0;
  /// Simulated time at which loading began (cracks.csv times count from it).
  virtual double loading_start_time_s() const = 0;
  /// Engine steps the loading is expected to take (for the automatic checkpoint interval).
  virtual double expected_loading_steps(const engine::Simulation& sim) const = 0;
  /// VTK: grain positions by id at the start of loading (displacements), the plane walls'
  /// drawn half size.
  virtual const std::vector<Vec3>& reference_positions_by_id() const = 0;
  virtual double wall_half_size_m() const = 0;

  /// Reduction, plots (under in.out_dir/plots), extra files; called once at the end.
  virtual LabTestReport summarize(const engine::Simulation& sim, const SummaryInputs& in) = 0;
};

/// One registration row.
struct LabTestType {
  std::string_view type;         ///< test.type, e.g. "ucs"
  std::string_view description;  ///< one line for the schema's help
  /// The sample.geometry word of the specimen it loads ("cylinder", "vnotch"; "" = any):
  /// a config that sets sample.geometry to another is refused.
  std::string_view specimen_geometry;
  /// Keys this test adds to [test] and [sample] (the run schema is the union over every
  /// registered test; a key two tests share is declared once, by the first row).
  std::vector<io::KeySpec> (*test_keys)() = nullptr;
  std::vector<io::KeySpec> (*sample_keys)() = nullptr;
  /// Validated config → the test with its options; InputError naming the key.
  std::unique_ptr<LabTest> (*parse)(const io::Config& cfg, const RunInputs& in) = nullptr;
};

/// Every registered test: the built-in rows, then those added by ARENITE_LAB_TEST.
const std::vector<LabTestType>& lab_test_types();
/// The row for `type`, or nullptr.
const LabTestType* find_lab_test(std::string_view type);
/// Adds a row (static initialisation of another translation unit).
void register_lab_test(const LabTestType& row);

struct LabTestRegistration {
  explicit LabTestRegistration(LabTestType (*row)()) { register_lab_test(row()); }
};

}  // namespace arenite::lab_tests

#define ARENITE_LAB_TEST(row_fn)                                                                  \
  static const ::arenite::lab_tests::LabTestRegistration arenite_lab_test_registration_##row_fn { \
    row_fn                                                                                        \
  }
