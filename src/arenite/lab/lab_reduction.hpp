// lab/lab_reduction.hpp — runs every reduction on a validated LabInput and builds the
// material the simulations read, with the provenance of each of its values.
//
// Promise: reduce_lab either returns the complete results or throws InputError naming the
// file whose data cannot be reduced (e.g. a PSA fit with a non-positive slope); it writes
// nothing. The material passes Material::validate(); `material_provenance` has one entry
// per key of model::material_schema(): "measured: VALUE ± SD (METHOD, n=N)", "derived: …"
// or "default (Table 1)" / "default (paper §3)" / "default (Arenite)".
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "arenite/lab/isrm.hpp"
#include "arenite/lab/lab_config.hpp"
#include "arenite/lab/mohr_coulomb.hpp"
#include "arenite/lab/petrophysics.hpp"
#include "arenite/lab/photo_stress.hpp"
#include "arenite/lab/ultrasound.hpp"
#include "arenite/model/material.hpp"

namespace arenite::lab {

/// A parameter used by a reduction and where its value came from.
struct SourcedValue {
  double value = 0.0;
  std::string source;  ///< "given in LAB.toml (FILE:LINE:COL)", "measured (…)", "default (…)"
};

struct MohrCoulombPoint {
  std::string id;
  double confining_pressure_pa = 0.0;
  double peak_axial_stress_pa = 0.0;
  std::string source;  ///< "compression_test" or "triaxial_peak"
};

struct StiffnessRatioChoice {
  double value = 2.5;
  std::optional<double> sd;
  std::optional<std::size_t> n;
  StiffnessRatioSource source = StiffnessRatioSource::Default;
  std::string description;  ///< one line for the report and the material comment
};

struct LabResults {
  LabInput input;
  std::optional<PetrophysicsSummary> petrophysics;
  std::optional<UltrasoundSummary> ultrasound;
  std::string ultrasound_density_source;
  std::optional<PackStructure> pack;  ///< C, φ, R used for the ultrasound Sn, St
  std::map<std::string, std::string> pack_sources;
  std::optional<PhotoStressResult> photo_stress;
  std::map<std::string, SourcedValue> photo_stress_parameters;  ///< E, ν, φ, C, d
  std::optional<AgreementTest> k_agreement;             ///< PSA K0 vs ultrasound micromechanical K
  std::vector<IsrmResult> compression_tests;            ///< parallel to input.compression_tests
  std::optional<SampleStats> static_youngs_modulus_pa;  ///< over the UCS tests (σ3 = 0)
  std::optional<SampleStats> static_poisson_ratio;
  std::optional<SampleStats> ucs_pa;
  std::vector<MohrCoulombPoint> mohr_coulomb_points;
  std::optional<MohrCoulombFit> mohr_coulomb;
  StiffnessRatioChoice stiffness_ratio;
  model::Material material;
  std::map<std::string, std::string> material_provenance;
  std::vector<std::string> notes;  ///< warnings worth reading
};

LabResults reduce_lab(const LabInput& input);

}  // namespace arenite::lab
