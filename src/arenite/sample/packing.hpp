// sample/packing.hpp — the grain assembly of a specimen: grain shapes and sizes from the
// clump mix, packed to the frictionless jamming point inside the specimen geometry.
//
// Promise: pack_grains() draws N grain shapes from the clump library in the requested
// proportions (counts by largest remainder, shuffled by the seed), grain equivalent-volume
// radii (3V/4π)^(1/3) uniform in [r_min, ratio·r_min] (PFC's convention, applied to the
// grains: the paper's "grain radius ratio"), uniformly random orientations,
// and packs them with jam_grains() (sample/jamming.hpp: FIRE energy minimisation,
// compression and bisection to the jamming point): the result is the densest
// force-free state, grains at rest, contacts at vanishing gaps, the sphere size set by
// the jamming density of this mix in this geometry. It reports the measured union
// porosity (sample/structure.hpp) and the overlaps. Same options → same bits for any
// thread count; another seed → another packing.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "arenite/sample/geometry.hpp"
#include "arenite/sample/overgrowth.hpp"

namespace arenite::sample {

struct ClumpMixEntry {
  std::string name;       ///< clump library name ("sphere", "doublet", ...)
  double fraction = 0.0;  ///< fraction of the grains (the entries sum to 1)
};

struct PackingOptions {
  std::size_t grains = 20000;
  std::vector<ClumpMixEntry> clump_mix{{"sphere", 1.0}};
  double radius_ratio = 1.66;  ///< largest / smallest grain equivalent-volume radius
  std::uint64_t seed = 1;
  std::function<void(const std::string&)> progress;  ///< one line per stage
};

struct PackingResult {
  GrainSpheres grains;  ///< world frame, sphere 0 of each grain first
  std::vector<std::string> template_of_grain;
  std::vector<double> grain_volume_m3;  ///< per grain: union volume (template volume × scale³)
  double porosity = 1.0;                ///< measured (union ∩ specimen)
  double porosity_uncertainty = 0.0;
  double mean_overlap_fraction = 0.0;   ///< mean δ/min(r) over overlapping pairs
  double max_overlap_fraction = 0.0;    ///< largest δ/min(r), pairs and boundary
  double nominal_solid_fraction = 0.0;  ///< Σ grain volumes / V at the result
  double jammed_solid_fraction = 0.0;   ///< lowest state found jammed
  long fire_iterations = 0;
  int stages = 0;
};

/// Throws std::invalid_argument for impossible options (fewer than 2 grains, unknown
/// clump name, negative fractions or fractions not summing to 1, radius ratio outside
/// [1, 10]).
PackingResult pack_grains(const SpecimenGeometry& geometry, const PackingOptions& options);

}  // namespace arenite::sample
