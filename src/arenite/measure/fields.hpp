// measure/fields.hpp — grain-scale fields: Love–Weber stress per grain and the velocity and
// displacement of the grains on the vertical mid-section (the paper's Fig. 11).
//
// Promise:
//   grain_stresses: per grain (current index order) the average stress tensor
//     σ_g = −(1/V_g) Σ_c (x_c − x_g) ⊗ f_c  over its contacts, intact bonds and wall
//     contacts (Love 1927; Weber 1966), compression positive, V_g = grain volume/(1 − φ)
//     with φ the given porosity (the grain's share of the bulk), grain volume = m/ρ;
//   capture_section: the grains whose centres lie within ±half_thickness_m of the vertical
//     plane y = y0 (front view x–z), with their velocity and their displacement from the
//     reference positions (indexed by stable grain id), at one stage of loading.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "arenite/engine/simulation.hpp"

namespace arenite::measure {

std::vector<Mat3> grain_stresses(const engine::Simulation& sim, double porosity);

struct SectionSnapshot {
  std::string label;
  double time_s = 0.0;
  double axial_strain = 0.0;
  double axial_stress_pa = 0.0;
  std::vector<double> x_m, z_m;        ///< grain centres in the section plane
  std::vector<double> vx_m_s, vz_m_s;  ///< in-plane velocity components
  std::vector<double> speed_m_s;       ///< resultant |v| (3D)
  std::vector<double> ux_m, uz_m;      ///< in-plane displacement components
  std::vector<double> displacement_m;  ///< resultant |u| (3D)
  std::size_t size() const { return x_m.size(); }
  double max_speed_m_s() const;
  double max_displacement_m() const;
};

/// `reference_by_id[id]` is each grain's position at the reference stage.
SectionSnapshot capture_section(const engine::Simulation& sim,
                                const std::vector<Vec3>& reference_by_id, double y0_m,
                                double half_thickness_m);

/// Positions of every grain indexed by stable id.
std::vector<Vec3> positions_by_id(const engine::Simulation& sim);

}  // namespace arenite::measure
