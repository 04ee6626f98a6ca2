// sample/specimen.hpp — a built specimen: grains (clumps of spheres), cement bonds, the
// geometry they fill and the structure measured on them. The hand-over from the specimen
// builder to the lab tests.
//
// Promise: a Specimen is a pure value: make_simulation() creates a fresh engine state
// from it (grains at rest, bonds intact, no walls) for any material, so one expensive
// packing serves many tests (K = 1 and K = 2.5, several confining pressures, calibration
// runs). Bond strengths are stored as standard-normal deviates and turned into strengths
// with the material's mean and SD at that moment: σc = mean + SD·z (clipped to stay > 0).
// save_specimen/load_specimen write and read DIR/specimen.bin (versioned, checksummed,
// written atomically) and DIR/specimen.json (the summary: grains, spheres, bonds,
// porosity, coordination_number, radius_ratio (grain equivalent radius), sphere_radius_ratio,
// build_wall_s, …); a corrupt, truncated or
// foreign file is refused with InputError naming the file and what is wrong.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arenite/engine/simulation.hpp"
#include "arenite/model/material.hpp"
#include "arenite/sample/geometry.hpp"

namespace arenite::sample {

struct SpecimenBond {
  std::uint32_t sphere_a = 0, sphere_b = 0;  ///< global sphere indices (grain order)
  double normal_strength_deviate = 0.0;      ///< z: σc = mean + SD·z
  double shear_strength_deviate = 0.0;
  /// The bond's geometric radius from the builder (`bond_radius = "neck"`: the radius of
  /// the overlap lens' neck); the simulation's R̄ is λ̄ × this. 0: R̄ = λ̄·min(Ra, Rb).
  double radius_m = 0.0;
};

/// How the specimen reached its porosity and made its cement (docs/specimen.md).
struct CementationStats {
  /// "overlap" (the jammed grains' spheres inflated into their neighbours, contacts from
  /// reference overlaps δ⁰), "overgrowth" (member spheres grown into the pores; every
  /// specimen written before format version 3) or "arrays" (given as arrays,
  /// sample/specimen_arrays.hpp)
  std::string method = "overgrowth";
  /// make_simulation() adopts the overlaps at creation as reference overlaps δ⁰
  bool reference_overlaps = false;
  double inflation_factor = 1.0;  ///< s (overlap; 1 otherwise)
  double packed_porosity = 0.0;   ///< of the jammed packing before inflation or growth
  double core_porosity = -1.0;  ///< farther than 2 mean sphere diameters from the walls (−1: n/a)
  std::size_t overlapping_pairs = 0;             ///< sphere pairs of different grains that overlap
  double reference_overlap_mean_fraction = 0.0;  ///< δ⁰ / min(Ra, Rb), mean over those pairs
  double reference_overlap_max_fraction = 0.0;   ///< and the largest
  double installation_gap_m = 0.0;               ///< bonds across gaps up to this (overlap method)
  std::string bond_radius = "smaller_sphere";    ///< "smaller_sphere" (λ̄·min(Ra, Rb)) or "neck"
  double bond_radius_mean_m = 0.0, bond_radius_min_m = 0.0, bond_radius_max_m = 0.0;  ///< R̄
};

/// The uncemented-skeleton check of a specimen (lab_tests/skeleton_check.hpp): a proxy of it
/// with the same builder options and seed, consolidated at σ3, its bonds removed, loaded
/// triaxially; the mobilised friction angle asin((σ1/σ3 − 1)/(σ1/σ3 + 1)).
struct SkeletonCheck {
  bool done = false;
  std::size_t grains = 0;  ///< of the proxy
  double confining_pressure_pa = 0.0;
  double friction_coefficient = 0.0;  ///< μ of the check's material
  double friction_angle_peak_deg = 0.0;
  double friction_angle_end_deg = 0.0;  ///< at the last record (softening: below the peak)
  double axial_strain_at_peak = 0.0;
  bool peak_reached = false;
};

struct SpecimenStats {
  std::size_t grains = 0, spheres = 0, bonds = 0;
  double porosity = 0.0;              ///< 1 − V(union of grains ∩ specimen)/V(specimen)
  double porosity_uncertainty = 0.0;  ///< of the measurement (1 SD)
  double coordination_number = 0.0;   ///< 2·bonds/grains
  /// The paper's grain radius ratio: largest / smallest grain equivalent-volume radius
  /// (3V/4π)^(1/3) of the clump union (for single-sphere grains the sphere ratio).
  double radius_ratio = 0.0;
  double sphere_radius_ratio = 0.0;         ///< largest/smallest sphere, members included
  double packed_sphere_radius_ratio = 0.0;  ///< over the spheres packed (0: not recorded)
  double mean_grain_radius_m = 0.0;         ///< equivalent-volume radius
  double upscaling_factor = 0.0;            ///< model grain size / real grain size
  double build_wall_s = 0.0;
  double relaxation_stress_pa = 0.0;  ///< isotropic stress the packing was relaxed to
  std::uint64_t seed = 0;
  std::map<std::string, double> clump_mix;  ///< template name → fraction of grains
  std::vector<std::string> notes;           ///< what the builder decided and why
  CementationStats cementation;
  SkeletonCheck skeleton;
};

struct Specimen {
  std::shared_ptr<const SpecimenGeometry> geometry;
  model::Material material;  ///< the material it was built for
  std::vector<engine::GrainSpec> grains;
  std::vector<SpecimenBond> bonds;
  SpecimenStats stats;

  /// A fresh simulation of this specimen with `material` (stiffnesses, friction, damping
  /// and strength distributions) and engine options; no walls yet. A specimen made by
  /// cemented-contact overlap starts its contacts from their reference overlaps
  /// (Simulation::adopt_overlaps_as_reference), so it is force-free at rest.
  engine::Simulation make_simulation(const model::Material& material,
                                     const engine::EngineOptions& options) const;
  /// The summary written to specimen.json.
  nlohmann::json summary_json() const;
};

/// Largest / smallest equivalent-volume radius (3V/4π)^(1/3) over grains of volumes
/// `volumes_m3` (all > 0; 0 for an empty list).
double grain_radius_ratio(const std::vector<double>& volumes_m3);

void save_specimen(const Specimen& specimen, const std::filesystem::path& dir);
Specimen load_specimen(const std::filesystem::path& dir);

}  // namespace arenite::sample
