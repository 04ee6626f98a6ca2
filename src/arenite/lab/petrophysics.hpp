// lab/petrophysics.hpp — porosity and densities by the saturation and calliper technique
// (ISRM suggested methods, Franklin 1979, in Ulusay & Hudson 2007), with the buoyancy
// technique as a cross-check when the submerged mass is given.
//
// Promise, per cylindrical sample (SI units):
//   bulk volume (calliper)   V  = π d² L / 4
//   pore volume              Vv = (M_sat − M_dry)/ρw
//   porosity                 n  = Vv / V
//   dry bulk density         ρd = M_dry / V
//   saturated bulk density   ρsat = M_sat / V
//   grain (solid) density    ρs = M_dry / (V − Vv)        (= ρd/(1 − n))
// and with a submerged (buoyancy) mass M_sub:
//   bulk volume (buoyancy)   V_b = (M_sat − M_sub)/ρw, porosity n_b = Vv/V_b,
//   grain density            ρs_b = M_dry ρw/(M_dry − M_sub).
// Several samples give mean ± SD.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "arenite/lab/statistics.hpp"

namespace arenite::lab {

struct PetrophysicsSample {
  std::string id;
  double diameter_m = 0.0;
  double length_m = 0.0;
  double dry_mass_kg = 0.0;
  double saturated_mass_kg = 0.0;
  std::optional<double> submerged_mass_kg;
};

struct PetrophysicsSampleResult {
  std::string id;
  double bulk_volume_m3 = 0.0;
  double pore_volume_m3 = 0.0;
  double porosity = 0.0;
  double dry_density_kg_m3 = 0.0;
  double saturated_density_kg_m3 = 0.0;
  double grain_density_kg_m3 = 0.0;
  std::optional<double> buoyancy_bulk_volume_m3;
  std::optional<double> buoyancy_porosity;
  std::optional<double> buoyancy_grain_density_kg_m3;
};

/// Throws std::invalid_argument for non-positive dimensions or masses, M_sat < M_dry,
/// M_sub ≥ M_dry, or a pore volume not smaller than the bulk volume.
PetrophysicsSampleResult reduce_petrophysics_sample(const PetrophysicsSample& s,
                                                    double water_density_kg_m3 = 998.2);

struct PetrophysicsSummary {
  double water_density_kg_m3 = 998.2;
  std::vector<PetrophysicsSampleResult> samples;
  SampleStats porosity;
  SampleStats dry_density_kg_m3;
  SampleStats saturated_density_kg_m3;
  SampleStats grain_density_kg_m3;
  std::optional<SampleStats> buoyancy_porosity;  ///< over samples with a submerged mass
};

PetrophysicsSummary reduce_petrophysics(const std::vector<PetrophysicsSample>& samples,
                                        double water_density_kg_m3 = 998.2);

}  // namespace arenite::lab
