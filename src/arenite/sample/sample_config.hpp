// sample/sample_config.hpp — the [sample] section of a configuration and the options of
// the specimen builder.
//
// Promise: sample_schema() lists every [sample] key with its unit, range and default (the
// paper's specimen: a 38 mm x 90 mm cylinder, targets from the material: porosity 0.22,
// coordination number 9, radius ratio 1.66; kDefaultGrains grains, seed kDefaultSeed):
// the one [sample] schema of every command (`arenite sample`, `arenite run`, reproduce,
// calibrate's runs); sample_options_from_config() turns a
// validated section into SampleOptions, taking the targets and radius ratio from the
// material when the keys are absent. Keys relied on by scripts: sample.grains,
// sample.target_porosity, sample.target_coordination_number, sample.seed.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "arenite/io/config.hpp"
#include "arenite/model/material.hpp"
#include "arenite/sample/geometry.hpp"
#include "arenite/sample/packing.hpp"

namespace arenite::sample {

/// How the jammed grains reach the target porosity (docs/specimen.md).
enum class Cementation : std::uint8_t {
  /// every member sphere inflated about its own centre by one factor until the porosity is
  /// reached; the overlaps at the contacts are the cement, kept as reference overlaps δ⁰
  /// (the default)
  Overlap = 0,
  /// member spheres grown into the pores (auto clump mix; a diagnostic since the grains it
  /// makes interlock: docs/lab-tests.md, "The uncemented skeleton")
  Overgrowth = 1,
};
/// The bond radius R̄ the overlap method gives its bonds (× λ̄ = bond_radius_multiplier).
enum class BondRadiusRule : std::uint8_t {
  SmallerSphere = 0,  ///< R̄ = λ̄·min(Ra, Rb) (Potyondy & Cundall 2004)
  Neck = 1,           ///< R̄ = λ̄ × the neck radius of the overlap lens
};

/// sample.grains and sample.seed when the config does not give them (every command).
inline constexpr std::size_t kDefaultGrains = 2000;
inline constexpr std::uint64_t kDefaultSeed = 42;

struct SampleOptions {
  std::shared_ptr<const SpecimenGeometry> geometry = std::make_shared<CylinderSpecimen>();
  std::size_t grains = 20000;
  double target_porosity = 0.22;
  double target_coordination_number = 9.0;
  double porosity_tolerance = 0.005;  ///< absolute
  /// the overlap method's coordination number emerges; Table 1 observes 8–12 around 9
  double coordination_tolerance = 1.5;
  Cementation cementation = Cementation::Overlap;
  /// overlap: grain pairs within this gap (fraction of the mean sphere radius) are bonded
  /// besides the overlapping ones
  double bond_installation_gap_fraction = 0.02;
  BondRadiusRule bond_radius = BondRadiusRule::SmallerSphere;
  std::uint64_t seed = 1;
  /// "auto": doublets and triplets jammed, then (overgrowth) grown in place into clumps of
  /// up to max_spheres_per_grain overlapping spheres until the porosity is reached;
  /// otherwise the library mix given here is jammed as is (no overgrowth). Either is
  /// inflated to the porosity by the overlap method.
  bool auto_clump_mix = true;
  std::vector<ClumpMixEntry> clump_mix{{"sphere", 1.0}};
  int max_spheres_per_grain = 16;
  /// Overgrowth member spheres are at least this fraction of the smallest packed sphere
  /// (1: no sphere smaller than the packed ones, but then the porosity bottoms out near
  /// 0.28; 0.5 reaches 0.22 with the sphere radius ratio twice the packed spheres' 1.82).
  /// The grain radius ratio (equivalent radii) is kept by the proportional overgrowth.
  double min_member_radius_fraction = 0.5;
  /// A member's centre lies within core radius + member_reach × its own radius of the
  /// grain's first sphere (< 1: it always overlaps that sphere).
  double member_reach = 0.8;
  /// Gap (fraction of the mean packed sphere radius) an overgrowth member leaves to other
  /// grains: members do not create touching contacts, so the bonds beyond the packing's
  /// own contacts come from the gap tolerance.
  double overgrowth_clearance_fraction = 0.01;
  /// Grain radius ratio: largest / smallest equivalent-volume radius (Table 1: 1.66).
  double radius_ratio = 1.66;
  /// Overgrowth: largest gap (fraction of the mean sphere radius) across which a bond may
  /// form; the builder picks the tolerance ≤ this that hits the target coordination number.
  double max_gap_fraction = 0.1;
  int threads = 0;  ///< OpenMP threads for the packing (0: the current setting)
};

const char* to_string(Cementation c);
const char* to_string(BondRadiusRule r);

io::SectionSpec sample_schema();
/// [sample.clump_mix]: fractions of library shapes (sphere, doublet, triplet, tetrad, rod3).
io::SectionSpec clump_mix_schema();
/// The [sample] + [sample.clump_mix] sections as one schema.
io::Schema sample_config_schema();
/// Reads every [sample] (and [sample.clump_mix]) key except the geometry ones into `o`:
/// grains, targets, tolerances, seed, radius ratio, clump growth (`arenite run` builds its
/// cylinder or V-notch block itself and shares these keys). `material` supplies the
/// default targets.
void read_structure_options(const io::Config& config, const model::Material& material,
                            SampleOptions& o);
/// Reads the validated sections; `material` supplies the default targets.
SampleOptions sample_options_from_config(const io::Config& config, const model::Material& material);

}  // namespace arenite::sample
