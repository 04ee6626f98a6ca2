// sample/lattice_pack.hpp — a quick bonded sphere assembly for benchmarks and tests.
//
// Promise: N spheres on a face-centred cubic lattice with nearest-neighbour distance
// d = r_min + r_max, radii drawn uniformly in [r_min, ratio·r_min] and then shrunk where
// they would overlap a neighbour (so none overlaps and many nearly touch), the block's
// base at z ≈ 0; the pairs with the smallest gaps are bonded until the average
// coordination number (2·bonds/grains) reaches the target (at most 12, the FCC neighbour
// count), with strength deviates for the material's normal distributions. Reproducible
// from the seed. The block is a Specimen, so Specimen::make_simulation (the one way from a
// specimen to an engine state) sets its strengths and bond radii. This is not the specimen
// builder (sample/builder): its structure is a lattice; it serves benchmarks and tests
// that need a quick bonded block.
#pragma once

#include <cstdint>

#include "arenite/model/material.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::sample {

struct LatticePackOptions {
  std::size_t grains = 1000;
  double radius_min_m = 0.5e-3;
  double radius_ratio = 1.66;
  double spacing_factor = 1.0;
  double coordination_number = 9.0;
  std::uint64_t seed = 42;
};

struct LatticePackInfo {
  Vec3 lo, hi;  ///< bounding box of the spheres (surfaces included)
  std::size_t bonds = 0;
  double coordination_number = 0.0;
};

/// The block for `material` (no geometry: its walls are the caller's); `info`, when given,
/// receives its bounding box and bond count. Throws std::invalid_argument for impossible
/// options.
Specimen lattice_pack_specimen(const model::Material& material, const LatticePackOptions& opt,
                               LatticePackInfo* info = nullptr);

/// Normal deviate from a 64-bit generator, independent of the standard library's
/// distribution implementations (Box–Muller on 53-bit uniforms), for reproducible strengths.
double standard_normal(std::uint64_t& state);
/// Uniform in [0,1) from the splitmix64 sequence.
double uniform01(std::uint64_t& state);

}  // namespace arenite::sample
