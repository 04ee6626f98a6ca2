// calibrate/calibration.hpp — `arenite calibrate CALIB.toml --out DIR`: CALIB.toml, the
// simulations behind each target, and the outputs.
//
// Promise: read_calibration validates CALIB.toml (schema: unknown keys with "did you
// mean", types, ranges, file:line:column), the material file, the base run config(s)
// through `arenite run`'s own parser at the starting point, and the scaled material at
// every parameter bound; anything wrong is an InputError (exit 2) before any output
// exists. run_calibration then drives calibrate::search() with a model whose every
// evaluation is one `arenite run` process per lab test the targets need (UCS; one triaxial
// per confining pressure; the Brazilian disc; direct tension), run in parallel, and writes
// into DIR atomically:
//   material.toml       the calibrated material (the best point), loadable by `arenite run`;
//   run-<test>.toml     a run config per test that uses it (reproduces the best runs);
//   calibration.json    status, message, free parameters, targets, `iterations` (one entry
//                       per simulation), `evaluations`, `final_errors`, the sensitivity
//                       matrix d ln(target)/d ln(parameter), the conflict analysis, and the
//                       verification runs of run-<test>.toml (rewritten after every step);
//   iterations.csv      the table of every simulation;
//   report.md           the same for people; plots/convergence.png (gnuplot);
//   runs/sim_NNN_<test>/ each simulation's own outputs, runs/sim_NNN_<test>.log its log.
// A progress line per simulation goes to stderr. Exit codes: 0 converged, 4 conflicting
// targets, 5 not converged (budget spent or search stalled), 2 bad input.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "arenite/calibrate/search.hpp"
#include "arenite/io/config.hpp"
#include "arenite/model/material.hpp"

namespace arenite::calibrate {

inline constexpr int kExitConflictingTargets = 4;
inline constexpr int kExitNotConverged = 5;

/// The CALIB.toml schema: [calibration], [search], [parameters.*], [targets.*].
io::Schema calibration_schema();

/// How a free parameter changes the material.
enum class ParameterKind { ModulusScale, StrengthScale, BondRadiusMultiplier, StiffnessRatio };

struct FreeParameter {
  ParameterKind kind;
  ParameterSpec spec;
};

/// One lab test the targets need.
struct LabTestCase {
  std::string name;  ///< "ucs", "triaxial_15mpa", "brazilian", "direct_tension"
  std::string type;  ///< test.type of its runs: "ucs", "triaxial", "brazilian", "direct_tension"
  std::filesystem::path base_config;
  std::string config_key;             ///< the [calibration] key that names base_config
  double confining_pressure_mpa = 0;  ///< 0: UCS and the tensile tests
  double base_max_axial_strain = 0.03;
  std::int64_t grains = 300;  ///< sample.grains of its runs
  /// further overrides of its runs (the Brazilian disc made from run_config: its geometry)
  std::vector<std::string> extra_overrides;
  bool tensile() const { return type == "brazilian" || type == "direct_tension"; }
};

struct CalibrationTarget {
  TargetSpec spec;
  std::size_t test = 0;     ///< index into CalibrationInputs::tests
  std::string result_key;   ///< summary.json results.<key>
  std::string unit;         ///< "MPa", "GPa", ""
  std::string description;  ///< human-readable
};

struct CalibrationInputs {
  std::filesystem::path file;
  std::filesystem::path material_file;
  model::Material
      material;  ///< the fixed (measured) inputs; free parameters scale or replace fields
  std::vector<FreeParameter> parameters;
  std::vector<CalibrationTarget> targets;
  std::vector<LabTestCase> tests;
  std::int64_t grains = 300;
  std::int64_t brazilian_grains = 0;  ///< 0: the disc at run_config's grain size
  int max_simulations = 12;
  int jobs = 2;
  bool verify = true;
  SearchOptions search;
  bool probe_all = false;  ///< search.jacobian = "probe"
};

/// Reads and validates everything (see header comment); throws InputError.
CalibrationInputs read_calibration(const std::filesystem::path& file,
                                   const std::vector<std::string>& overrides = {});

/// The material at a parameter point (natural units, in CalibrationInputs::parameters order).
model::Material material_at(const CalibrationInputs& in, const std::vector<double>& params);

/// The prior Jacobian d ln y / d ln p: E ∝ modulus scale, peak strengths (UCS, triaxial q,
/// Brazilian and direct tensile strengths) ∝ strength scale (known columns); radius multiplier and
/// stiffness ratio unknown (probed).
PriorJacobian prior_jacobian(const CalibrationInputs& in);

/// Runs the calibration; returns the exit code (0, kExitConflictingTargets, kExitNotConverged).
int run_calibration(const CalibrationInputs& in, const std::filesystem::path& out_dir,
                    const std::filesystem::path& exe);

}  // namespace arenite::calibrate
