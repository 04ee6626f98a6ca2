// lab/lab_config.hpp — the lab-data file (LAB.toml): its schema and its reading.
//
// Promise: lab_schema() is the single description of LAB.toml (keys with units in their
// names, ranges, defaults, required flags; see docs/lab.md for the full table). A LabInput
// exists only when the TOML matched the schema AND every CSV it points at (paths relative
// to LAB.toml) was read completely and passed the row checks; every problem is an
// InputError (exit code 2) naming FILE:LINE:COLUMN for TOML keys and FILE, row and column
// for CSV cells. Nothing is written while reading. All values in LabInput are SI.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "arenite/io/config.hpp"
#include "arenite/lab/isrm.hpp"
#include "arenite/lab/petrophysics.hpp"
#include "arenite/lab/photo_stress.hpp"
#include "arenite/lab/ultrasound.hpp"

namespace arenite::lab {

/// Which measurement gives the material's stiffness ratio K.
enum class StiffnessRatioSource {
  Auto,  ///< micromechanical ultrasound K if available, else PSA K0, else Table 1
  UltrasoundMicromechanical,  ///< K = (1 + ν)/(1 − 4ν) from the dynamic ν
  UltrasoundVelocityRatio,    ///< K = (Vp/Vs)²
  Psa,                        ///< K0 = k1/k2
  Default,                    ///< Table 1 (2.5)
};
std::string to_string(StiffnessRatioSource s);

struct UltrasoundInput {
  UltrasoundMeasurement measurement;  ///< bulk density 0 when not given (filled in later)
  bool density_given = false;
  bool from_transit_times = false;
  double length_m = 0.0;  ///< 0 when velocities were given
  double p_transit_time_s = 0.0, s_transit_time_s = 0.0;
  std::string origin;  ///< FILE:LINE:COLUMN of the entry
};

struct PhotoStressInput {
  std::filesystem::path csv;
  PhotoStressSteps steps;        ///< after the load-fraction filter
  std::vector<int> source_rows;  ///< CSV row of each step kept
  std::size_t rows_in_file = 0;
  double fit_load_fraction_max = 1.0;
  PhotoStressParameters parameters;  ///< E, ν, φ, C, d filled in by reduce_lab when not given
  bool youngs_modulus_given = false, poisson_ratio_given = false, porosity_given = false,
       coordination_number_given = false, grain_diameter_given = false;
};

struct CompressionTestInput {
  std::string id;
  std::filesystem::path csv;
  IsrmOptions options;
  std::vector<double> axial_stress_pa, axial_strain, lateral_strain;
  std::string origin;
};

struct TriaxialPeakInput {
  std::string id;
  double confining_pressure_pa = 0.0;
  double peak_axial_stress_pa = 0.0;
  std::string origin;
};

struct LabInput {
  std::filesystem::path lab_file;
  std::string name;
  StiffnessRatioSource stiffness_ratio_source = StiffnessRatioSource::Auto;
  bool friction_from_mohr_coulomb = true;
  bool moduli_from_compression_test = true;
  std::optional<double> coordination_number;
  std::optional<double> grain_diameter_min_m, grain_diameter_max_m;
  std::vector<UltrasoundInput> ultrasound;
  double water_density_kg_m3 = 998.2;
  std::vector<PetrophysicsSample> petrophysics;
  std::optional<PhotoStressInput> photo_stress;
  std::vector<CompressionTestInput> compression_tests;
  std::vector<TriaxialPeakInput> triaxial_peaks;
  std::string effective_config_toml;  ///< the validated configuration, defaults filled in
};

/// The LAB.toml schema.
io::Schema lab_schema();

/// Reads and validates LAB.toml (plus `--set section.key=value` overrides) and every CSV.
LabInput read_lab_input(const std::filesystem::path& lab_toml,
                        const std::vector<std::string>& overrides = {});

/// Columns the CSV files must have.
const std::vector<std::string>& psa_csv_columns();
const std::vector<std::string>& compression_csv_columns();

}  // namespace arenite::lab
