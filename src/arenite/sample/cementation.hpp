// sample/cementation.hpp — cemented-contact overlap: the jammed grains reach the target
// porosity by overlapping their neighbours at the contacts, not by growing into the pores.
//
// Promise (docs/specimen.md, "Cementation by overlap"; docs/physics.md §2.1, §12):
//   inflate_to_porosity() scales every member sphere about its own centre by one factor
//     s ≥ 1 (member offsets unchanged, so each grain keeps its shape's layout and the
//     grains keep their relative sizes), found by bisection on the measured union
//     porosity (sample/structure.hpp, one fixed line grid for every trial, so the measured
//     porosity falls monotonically with s) until it is within `tolerance` of the target.
//     Throws InputError when no s ≤ `max_inflation` reaches the target, naming the range.
//   lens_neck_radius() is the radius of the circle where two overlapping spheres' surfaces
//     meet (the neck of the cement lens): a² = Ra² − x², x = (d² + Ra² − Rb²)/(2d).
// The specimen's contacts then start from reference overlaps δ⁰ (the engine keeps them,
// engine/simulation.hpp: adopt_overlaps_as_reference), so the inflated assembly is
// force-free. Deterministic: same input → same bits, any thread count.
#pragma once

#include <cstddef>

#include "arenite/sample/geometry.hpp"
#include "arenite/sample/overgrowth.hpp"

namespace arenite::sample {

struct InflationOptions {
  double target_porosity = 0.22;
  double tolerance = 2e-4;     ///< stop when |φ(s) − target| ≤ this (absolute)
  double max_inflation = 1.5;  ///< largest s tried
  int max_iterations = 60;
  /// porosity line grid (sample/structure.hpp): lines per mean packed radius
  double lines_per_mean_radius = 8.0;
};

struct InflationResult {
  double inflation_factor = 1.0;  ///< s
  double porosity = 1.0;          ///< measured at s
  double porosity_uncertainty = 0.0;
  double packed_porosity = 1.0;  ///< measured at s = 1 on the same line grid
  int iterations = 0;            ///< porosity measurements made
};

/// Inflates `grains` in place (radii × s). `grains` must be the force-free jammed packing.
InflationResult inflate_to_porosity(const SpecimenGeometry& geometry, GrainSpheres& grains,
                                    const InflationOptions& options);

/// Radius of the neck circle of two spheres of radii ra, rb whose centres are `d` apart; 0
/// when they do not overlap, the smaller radius when one contains the other.
double lens_neck_radius(double ra, double rb, double d);

}  // namespace arenite::sample
