// lab_tests/lattice_cylinder.hpp — a quick bonded cylinder for tests and development: FCC
// lattice sites inside the cylinder, random radii, nearest neighbours bonded.
//
// Promise: make_lattice_cylinder returns a sample::Specimen (cylinder geometry, one-sphere
// grains, bonds with standard-normal strength deviates) with about `grains` grains: FCC
// nearest-neighbour distance d = cbrt(√2·V/N); radii uniform in [r_min, ratio·r_min] with
// r_min + ratio·r_min = d, shrunk where two neighbours would overlap (no overlaps); the
// nearest-neighbour pairs with the smallest gaps bonded until 2·bonds/grains reaches the
// target coordination number. Porosity is exact (no overlaps, all spheres inside).
// Deterministic from the seed. It is NOT the paper's specimen (sample/builder.hpp builds
// that): its structure is a lattice, so strengths and failure angles differ. Like every
// specimen it becomes a Simulation through sample::Specimen::make_simulation.
#pragma once

#include <cstdint>

#include "arenite/engine/simulation.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::lab_tests {

struct LatticeCylinderOptions {
  std::size_t grains = 2000;
  double diameter_m = 0.038;
  double height_m = 0.090;
  double radius_ratio = 1.66;
  double coordination_number = 9.0;
  std::uint64_t seed = 42;
};

sample::Specimen make_lattice_cylinder(const LatticeCylinderOptions& options,
                                       const model::Material& material);

}  // namespace arenite::lab_tests
