// lab_tests/lattice_block.hpp — a quick bonded specimen of any shape (V-notch block,
// cuboid, ...) cut from an FCC lattice, the block counterpart of lattice_cylinder.hpp.
//
// Promise: make_lattice_specimen returns a sample::Specimen of the given geometry (one-sphere
// grains, bonds with standard-normal strength deviates) with about `grains` grains: FCC
// nearest-neighbour distance d = cbrt(√2·V/N) (V the geometry's volume); sites at
// (i·h, j·h, d/2 + k·h), h = d/√2, i + j + k even (a column of sites on x = 0: the notch tip
// and the load line of the V-notch block), kept when the site lies at least d/2 inside the
// geometry (geometry.boundary_distance); radii uniform in [r_min, ratio·r_min] with
// r_min + ratio·r_min = d, shrunk where two neighbours would overlap and where a sphere
// would cross the boundary (so every sphere is inside and none overlaps); the
// nearest-neighbour pairs with the smallest gaps bonded until 2·bonds/grains reaches the
// target coordination number (≤ 12). Porosity = 1 − Σ sphere volumes / V, exact. Because the
// d/2 margin removes a surface layer, d is refined (up to 16 passes: d ← d·∛(kept/N), then
// bisection of log d once N is bracketed; stopping within 2 % of N) and the pass whose
// count is closest to N is kept (a thin block with few lattice planes across it can miss
// N by up to ~20 %: the count jumps by whole planes). The coordination number can stay below the
// target when the block is so small that its surface grains lack neighbours. Deterministic from the
// seed. Like the lattice cylinder it is a development stand-in for the builder's random packing
// (sample/builder.hpp): a lattice has its own elastic anisotropy and crack paths. Impossible
// options throw std::invalid_argument.
#pragma once

#include <cstdint>
#include <memory>

#include "arenite/sample/geometry.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::lab_tests {

struct LatticeSpecimenOptions {
  std::size_t grains = 3000;
  double radius_ratio = 1.66;
  double coordination_number = 9.0;
  std::uint64_t seed = 42;
};

sample::Specimen make_lattice_specimen(std::shared_ptr<const sample::SpecimenGeometry> geometry,
                                       const LatticeSpecimenOptions& options,
                                       const model::Material& material);

}  // namespace arenite::lab_tests
