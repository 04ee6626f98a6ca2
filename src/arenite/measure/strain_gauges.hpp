// measure/strain_gauges.hpp — the virtual specimen's gauges, read the way the lab reads a
// cylinder (rock-mechanics convention: compression positive; strains are plain fractions).
//
// Promise:
//   axial_strain        ε_a = (L0 − L)/L0 from the platen gap L (platen displacement);
//   axial_stress        σ1 = mean compressive platen force / initial cross-section A0;
//   LateralGauge        the "circumferential strain gauge": the outer grains whose centres
//                       lie within `radial_band_m` of the initial outer radius R0 and
//                       within ±half_height_m of mid-height, selected once by stable grain
//                       id; ε_l = −mean(r − r0)/R0 (negative when the specimen bulges),
//                       r = horizontal distance of the grain centre from the axis;
//   volumetric_strain   ε_v = ε_a + 2ε_l;   deviator_stress q = σ1 − σ3;
//   inertial_number     I = ε̇·d·√(ρ/p)  (GDR MiDi 2004; da Cruz et al. 2005);
//   mean_stress         p = (σ1 + 2σ3)/3.
// Bad arguments (non-positive lengths, no grains in the gauge) throw std::invalid_argument.
#pragma once

#include <cstdint>
#include <vector>

#include "arenite/engine/simulation.hpp"

namespace arenite::measure {

double axial_strain(double initial_gap_m, double gap_m);
double axial_stress_pa(double top_force_n, double bottom_force_n, double initial_area_m2);
inline double volumetric_strain(double axial, double lateral) {
  return axial + 2.0 * lateral;
}
inline double deviator_stress_pa(double sigma1_pa, double sigma3_pa) {
  return sigma1_pa - sigma3_pa;
}
inline double mean_stress_pa(double sigma1_pa, double sigma3_pa) {
  return (sigma1_pa + 2.0 * sigma3_pa) / 3.0;
}
/// I = ε̇·d·√(ρ/p); throws for p ≤ 0, d ≤ 0 or ρ ≤ 0.
double inertial_number(double strain_rate_per_s, double grain_diameter_m, double density_kg_m3,
                       double pressure_pa);
/// The strain rate that gives inertial number `target` (inverse of inertial_number).
double strain_rate_for_inertial_number(double target, double grain_diameter_m, double density_kg_m3,
                                       double pressure_pa);

/// ε_l = −mean(r_i − r0_i)/R0 over the given horizontal radii (pure function).
double lateral_strain(const std::vector<double>& initial_radii_m,
                      const std::vector<double>& current_radii_m, double specimen_radius_m);

class LateralGauge {
 public:
  LateralGauge() = default;
  /// Selects the gauge grains of `sim` now (their positions become the reference).
  /// axis_x, axis_y: the specimen axis; mid_height_z: the gauge centre.
  LateralGauge(const engine::Simulation& sim, double axis_x, double axis_y,
               double specimen_radius_m, double mid_height_z, double radial_band_m,
               double half_height_m);
  /// Current ε_l of `sim` (grains found by stable id).
  double read(const engine::Simulation& sim) const;
  /// Resets the reference radii to the current positions (start of axial loading).
  void rezero(const engine::Simulation& sim);
  std::size_t grain_count() const { return ids_.size(); }
  const std::vector<std::uint32_t>& grain_ids() const { return ids_; }
  const std::vector<double>& reference_radii() const { return r0_; }
  double specimen_radius_m() const { return radius_; }

  // plain state (checkpointable)
  double axis_x = 0.0, axis_y = 0.0;
  /// Reads or writes the whole gauge through an io/binary_archive.hpp archive.
  template <class Archive>
  void archive(Archive& ar) {
    ar(axis_x);
    ar(axis_y);
    ar(ids_);
    ar(r0_);
    ar(radius_);
  }

 private:
  std::vector<double> radii_now(const engine::Simulation& sim) const;
  std::vector<std::uint32_t> ids_;
  std::vector<double> r0_;
  double radius_ = 0.0;
};

}  // namespace arenite::measure
