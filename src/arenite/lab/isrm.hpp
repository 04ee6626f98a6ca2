// lab/isrm.hpp — reduction of a compression stress–strain curve by the ISRM suggested
// method (Bieniawski & Bernede 1979, in Ulusay & Hudson 2007). The SAME function reduces
// laboratory curves (arenite lab) and simulated curves (the lab_tests / measure stages),
// so experiment and simulation are compared number for number.
//
// Sign convention: rock mechanics, compression positive. Axial stress σ1 and axial strain
// ε_a are positive in compression; lateral (circumferential) strain ε_l is negative when the
// specimen expands. Strains are plain fractions (not %, not microstrain). Volumetric strain
// ε_v = ε_a + 2ε_l (positive = compaction). The curve is one loading path in time order,
// starting at the beginning of (deviatoric) loading.
//
// Promise of reduce_compression_curve (with σ3 = options.confining_pressure_pa, Δσ = σ1 − σ3):
//   peak: the largest σ1 (the UCS when σ3 = 0), its axial and lateral strain;
//   level stress σ_L = σ3 + level·(σ1,peak − σ3)  (level = 0.5: "50 % of the peak");
//   tangent E: slope of a local least-squares line σ1 vs ε_a over the pre-peak points with
//     Δσ within (level ± window)·Δσ_peak (at least 3 points; when fewer lie in the window,
//     the 3 pre-peak points closest in stress to σ_L);
//   secant E: (σ_L − σ1[0])/(ε_a(σ_L) − ε_a[0]) from the first point of the curve to the
//     first pre-peak crossing of σ_L (linear interpolation);
//   Poisson's ratio ν = −dε_l/dε_a, slope of a least-squares line over the same points;
//   the volumetric strain curve and its reversal (onset of dilation): the point of largest
//     ε_v, when the curve goes on past it (else no reversal);
//   post-peak drop: (σ1,peak − lowest σ1 after the peak)/Δσ_peak, when there are points
//     after the peak.
// Impossible input — different lengths, fewer than 3 points up to the peak, non-finite
// values, a peak not above σ3, axial strain not changing — throws std::invalid_argument
// naming the problem (callers reading a file add its name).
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "arenite/lab/statistics.hpp"

namespace arenite::lab {

struct IsrmOptions {
  double confining_pressure_pa = 0.0;  ///< σ3 held during axial loading (0: UCS)
  double tangent_level = 0.5;          ///< fraction of the peak deviator for tangent E
  double tangent_window = 0.1;         ///< half-width of the fit window, fraction of peak
};

struct IsrmResult {
  double confining_pressure_pa = 0.0;
  std::size_t peak_index = 0;
  double peak_axial_stress_pa = 0.0;  ///< UCS when σ3 = 0
  double peak_deviator_stress_pa = 0.0;
  double axial_strain_at_peak = 0.0;
  double lateral_strain_at_peak = 0.0;
  double level_stress_pa = 0.0;  ///< σ_L
  double axial_strain_at_level = 0.0;
  double tangent_youngs_modulus_pa = 0.0;
  double secant_youngs_modulus_pa = 0.0;
  double poisson_ratio = 0.0;
  LineFit tangent_fit;                   ///< σ1 [Pa] vs ε_a
  LineFit poisson_fit;                   ///< ε_l vs ε_a (slope = −ν)
  std::vector<std::size_t> fit_indices;  ///< the points used by both fits
  std::vector<double> volumetric_strain;
  double max_volumetric_strain = 0.0;
  std::optional<std::size_t> volumetric_reversal_index;
  std::optional<double> volumetric_reversal_stress_pa;
  std::optional<double> volumetric_reversal_axial_strain;
  std::optional<double> post_peak_drop_fraction;
};

IsrmResult reduce_compression_curve(const std::vector<double>& axial_stress_pa,
                                    const std::vector<double>& axial_strain,
                                    const std::vector<double>& lateral_strain,
                                    const IsrmOptions& options = {});

}  // namespace arenite::lab
