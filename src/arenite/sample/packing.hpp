// sample/packing.hpp — the dynamic packing procedure: a dense random assembly of clumped
// grains inside a specimen geometry, brought to a target porosity.
//
// Promise: pack_grains() returns N rigid clumps (shapes from the clump library, in the
// requested proportions, random orientations, member-sphere radii uniform in
// [r_min, ratio·r_min]) inside the geometry's walls, at rest, with the union porosity
// (sample/structure.hpp) at the target within `porosity_tolerance`, or throws InputError
// saying which porosity range this clump mix reaches. Procedure (docs/specimen.md,
// "Specimen builder"): (1) random sequential placement of the grains at a small size
// (no overlaps); (2) radius expansion in stages to the size whose solid volume is
// (1 − φ)·V, with friction off and local damping on, against frictionless walls, each
// stage relaxed dynamically by the engine; (3) further expansion (compaction) while the
// measured porosity is above the target, up to `max_mean_overlap_fraction`; (4) an
// undo step if it overshoots (sizes rescaled by the porosity-interpolated factor) and
// relaxation with the real contact stiffness, so the remaining contact stress is the
// small isotropic stress the walls measure. Same seed → same bits (the engine is
// deterministic for any thread count); another seed → another packing.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "arenite/engine/simulation.hpp"
#include "arenite/model/material.hpp"
#include "arenite/sample/geometry.hpp"

namespace arenite::sample {

struct ClumpMixEntry {
  std::string name;        ///< clump library name ("sphere", "doublet", ...)
  double fraction = 0.0;   ///< fraction of the grains (the entries sum to 1)
};

struct PackingProgress {
  std::string stage;        ///< "placement", "expansion", "compaction", "relaxation"
  double porosity = 1.0;    ///< current estimate (union, measured or from volumes)
  double pressure_pa = 0.0; ///< mean wall stress
  double elapsed_s = 0.0;
  std::uint64_t steps = 0;
};

struct PackingOptions {
  std::size_t grains = 20000;
  std::vector<ClumpMixEntry> clump_mix{{"sphere", 1.0}};
  double radius_ratio = 1.66;        ///< largest / smallest member-sphere radius
  double target_porosity = 0.22;
  double porosity_tolerance = 0.004; ///< |achieved − target| allowed before refusing
  std::uint64_t seed = 1;
  /// Contact modulus during expansion = factor × material modulus (soft grains move in
  /// fewer, larger time steps; the final relaxation uses the material's own modulus).
  double packing_stiffness_factor = 0.02;
  /// Largest mean overlap / sphere radius the compaction may create to reach the target
  /// (beyond it the packing would carry a stress the cement cannot hold).
  double max_mean_overlap_fraction = 0.02;
  double relaxation_stress_pa = 1e6;  ///< isotropic stress the packing is relaxed to
  int threads = 0;
  std::function<void(const PackingProgress&)> progress;  ///< called every progress_interval_s
  double progress_interval_s = 3.0;
};

struct PackingResult {
  std::vector<engine::GrainSpec> grains;  ///< at rest, in placement order
  std::vector<std::string> template_of_grain;
  double porosity = 1.0;             ///< measured (union ∩ specimen)
  double porosity_uncertainty = 0.0;
  double wall_stress_pa = 0.0;       ///< mean wall stress at the end
  double mean_overlap_fraction = 0.0;  ///< mean overlap / smaller radius over contacts
  double min_sphere_radius_m = 0.0, max_sphere_radius_m = 0.0;
  std::uint64_t steps = 0;
  std::vector<std::string> notes;
};

/// Packs inside `geometry`. A V-notch block is packed as its bounding block and the
/// grains whose centres fall in the notch are removed. Throws InputError for a target the
/// mix cannot reach (with the reachable range) and std::invalid_argument for impossible
/// options (unknown clump name, fractions not summing to 1, no grains).
PackingResult pack_grains(const SpecimenGeometry& geometry, const model::Material& material,
                          const PackingOptions& options);

}  // namespace arenite::sample
