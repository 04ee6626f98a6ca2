// sample/specimen_arrays.hpp — a specimen from arrays: a packing measured elsewhere (X-ray
// tomography: sphere centres, radii, grain labels, cemented contacts) as a Specimen the
// lab tests run on (the Python module's Specimen.from_arrays, docs/python.md).
//
// Promise: every value is checked before anything is built, and a bad one is an InputError
// naming the array, the index and the value: a non-finite coordinate or radius, a radius
// <= 0, arrays of different lengths, a bond naming a grain id that no sphere has, a grain
// bonded to itself, a pair bonded twice, a grain whose spheres do not touch. Spheres with
// one grain id form one rigid grain (grains in order of first appearance of their id,
// spheres in row order); its mass properties are those of the union of its spheres at the
// material's grain density (model/clump_shape.hpp). A bond between two grains joins their
// closest sphere pair (smallest surface gap), R̄ = λ̄·min(Ra, Rb), its strength deviates
// drawn from `seed`. With reference_overlaps the overlaps present become the contacts'
// reference overlaps δ⁰ (the packing is at rest as measured). The geometry is the bounding
// cylinder along z; porosity is reported against it. SI units.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "arenite/math/vec.hpp"
#include "arenite/model/material.hpp"
#include "arenite/sample/specimen.hpp"

namespace arenite::sample {

struct SpecimenArrays {
  std::vector<Vec3> positions;          ///< sphere centres, m
  std::vector<double> radii;            ///< m, one per sphere
  std::vector<std::int64_t> grain_ids;  ///< one per sphere; empty: every sphere its own grain
  std::vector<std::pair<std::int64_t, std::int64_t>> bonds;  ///< grain-id pairs to cement
  std::uint64_t seed = 42;                                   ///< bond strength deviates
  bool reference_overlaps = true;
};

Specimen specimen_from_arrays(const SpecimenArrays& arrays, const model::Material& material);

}  // namespace arenite::sample
