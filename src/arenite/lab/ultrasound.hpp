// lab/ultrasound.hpp — dynamic elastic constants and the grain contact stiffness ratio K
// from ultrasonic P and S wave velocities (ISRM suggested method, Aydin 2014).
//
// Promise, per sample (SI units throughout):
//   Vp = L/tp, Vs = L/ts;
//   E_dyn = ρ Vs² (3Vp² − 4Vs²)/(Vp² − Vs²),  ν_dyn = (Vp² − 2Vs²)/(2(Vp² − Vs²));
//   G = ρVs², M = ρVp² (P-wave modulus), K_bulk = ρ(Vp² − 4/3 Vs²);
//   the velocity (wave-modulus) ratio K_v = M/G = (Vp/Vs)²;
//   the micromechanical stiffness ratio K_m = Sn/St of a random pack of identical spheres
//   under uniform strain (Digby / Walton form, Mavko et al. 2009, The Rock Physics
//   Handbook, 2nd ed., granular media): K_bulk = C(1−φ)Sn/(12πR), G = C(1−φ)(Sn + 1.5 St)/(20πR),
//   hence ν = (K_m − 1)/(4K_m + 1) and K_m = (1 + ν)/(1 − 4ν). The inversion exists only for −1 < ν
//   < 0.25 (St > 0); outside it the sample is reported as not invertible, never as a number. With
//   C, φ and R also the contact stiffnesses Sn, St (N/m) themselves.
// Several samples are summarised as mean ± SD (SD with n − 1); the micromechanical K over
// the invertible samples only, with their count.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "arenite/lab/statistics.hpp"

namespace arenite::lab {

/// Wave velocity L/t, m/s. Throws std::invalid_argument unless L > 0 and t > 0.
double wave_velocity(double length_m, double transit_time_s);

/// One ultrasound sample: velocities (from transit times or given) and bulk density.
struct UltrasoundMeasurement {
  std::string id;
  double p_velocity_m_s = 0.0;
  double s_velocity_m_s = 0.0;
  double bulk_density_kg_m3 = 0.0;
};

/// Grain-scale structure needed for the contact stiffnesses Sn, St (optional).
struct PackStructure {
  double coordination_number = 9.0;
  double porosity = 0.22;
  double grain_radius_m = 40e-6;
};

struct UltrasoundSampleResult {
  std::string id;
  double p_velocity_m_s = 0.0;
  double s_velocity_m_s = 0.0;
  double bulk_density_kg_m3 = 0.0;
  double dynamic_youngs_modulus_pa = 0.0;
  double dynamic_poisson_ratio = 0.0;
  double dynamic_shear_modulus_pa = 0.0;
  double dynamic_bulk_modulus_pa = 0.0;
  double p_wave_modulus_pa = 0.0;
  double velocity_ratio_stiffness = 0.0;                   ///< (Vp/Vs)²
  std::optional<double> micromechanical_stiffness_ratio;   ///< empty: ν ≥ 0.25, no inversion
  std::optional<double> normal_contact_stiffness_n_per_m;  ///< Sn (needs PackStructure)
  std::optional<double> shear_contact_stiffness_n_per_m;   ///< St (needs PackStructure, ν < 0.25)
};

/// Dynamic Poisson's ratio from the velocities.
double dynamic_poisson_ratio(double p_velocity_m_s, double s_velocity_m_s);
/// Dynamic Young's modulus, Pa.
double dynamic_youngs_modulus(double p_velocity_m_s, double s_velocity_m_s, double density_kg_m3);
/// K = (1 + ν)/(1 − 4ν) for −1 < ν < 0.25, empty otherwise.
std::optional<double> micromechanical_stiffness_ratio(double poisson_ratio);
/// ν = (K − 1)/(4K + 1), the forward relation (K > 0).
double pack_poisson_ratio(double stiffness_ratio);

/// Reduces one sample. Throws std::invalid_argument for non-positive velocities or density,
/// or (Vp/Vs)² ≤ 4/3 (negative bulk modulus: not an elastic solid).
UltrasoundSampleResult reduce_ultrasound_sample(const UltrasoundMeasurement& m,
                                                const std::optional<PackStructure>& pack = {});

struct UltrasoundSummary {
  std::vector<UltrasoundSampleResult> samples;
  SampleStats p_velocity_m_s;
  SampleStats s_velocity_m_s;
  SampleStats dynamic_youngs_modulus_pa;
  SampleStats dynamic_poisson_ratio;
  SampleStats velocity_ratio_stiffness;
  /// Over the invertible samples; empty when none is invertible.
  std::optional<SampleStats> micromechanical_stiffness_ratio;
  std::optional<SampleStats> normal_contact_stiffness_n_per_m;
  std::optional<SampleStats> shear_contact_stiffness_n_per_m;
  std::vector<std::string> not_invertible;  ///< ids of samples with ν ≥ 0.25
};

/// Reduces every sample and summarises (at least one sample).
UltrasoundSummary reduce_ultrasound(const std::vector<UltrasoundMeasurement>& samples,
                                    const std::optional<PackStructure>& pack = {});

}  // namespace arenite::lab
