// sample/jamming.hpp — a jammed, frictionless random packing of polydisperse grains (rigid
// clumps of overlapping spheres) inside a specimen geometry, by energy minimisation
// instead of dynamics.
//
// Promise: jam_grains() places the given grains (shapes up to one common scale factor)
// at random positions and orientations inside the geometry and finds, by compression and bisection
// on the scale, the smallest scale at which the soft harmonic overlap energy (sphere–sphere and
// sphere–boundary face, between spheres of different grains) can no longer be minimised
// to zero: the frictionless jamming point
// (O'Hern, Silbert, Liu & Nagel, PRE 68, 011306, 2003). Each state is minimised with
// FIRE (Bitzek et al., PRL 97, 170201, 2006). The returned packing is the densest state
// found unjammed, within `scale_tolerance` below the jamming point: energy (overlaps)
// minimised to zero, at rest, contacts at vanishing gaps (max and mean overlaps
// reported). A clump is held rigid by stiff springs between all its member pairs (all
// pairwise distances fixed = rigid); at zero energy they are at their rest lengths, so
// the returned members keep the shape to ~1e-5 of a radius. The grains come back in a
// spatially sorted order, not the input order. Equations: docs/physics.md
// "Specimen packing". The force, neighbour-list and update loops run on the OpenMP
// threads (each sphere writes only its own slots) and the FIRE reductions are summed over
// fixed chunks of 1024 spheres in chunk order, so the result is bit-identical for a seed
// whatever the thread count; another seed → another packing. (The builder picks the
// thread count from the load: on busy cores the three loops per iteration are many times
// slower with two threads, docs/specimen.md "Threads".)
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "arenite/math/vec.hpp"
#include "arenite/sample/geometry.hpp"

namespace arenite::sample {

struct JammingOptions {
  std::uint64_t seed = 1;
  /// Stop the bisection when jammed and unjammed radius scales differ by less than this.
  double scale_tolerance = 1e-3;
  /// Nominal solid fraction Σ(grain volumes)/V of the random start (overlapping; when
  /// that is already jammed the packing is decompressed in the same steps first).
  double start_solid_fraction = 0.62;
  /// Compression step of the nominal solid fraction before jamming is found.
  double compression_step = 0.03;
  int max_fire_iterations =
      1000;  ///< per minimisation (a state still not at zero energy then counts as jammed)
  int max_stages = 80;                               ///< compressions + bisections
  std::function<void(const std::string&)> progress;  ///< one line per stage
};

/// A grain shape at scale 1: member centres (any body frame) and radii, union volume.
struct RigidShape {
  std::vector<Vec3> offsets_m;
  std::vector<double> radii_m;
  double volume_m3 = 0.0;
};

struct JammedPacking {
  std::vector<std::vector<Vec3>> centres;  ///< per grain, world frame, metres
  std::vector<std::vector<double>> radii;  ///< per grain, metres (input radii × scale)
  std::vector<std::size_t> input_index;    ///< per grain: its index in the input shapes
  double scale = 1.0;                      ///< factor applied to the input radii
  double nominal_solid_fraction =
      0.0;  ///< Σ(grain volumes)/V (overlaps between grains counted twice)
  double mean_overlap_fraction = 0.0;  ///< mean δ/min(r_a, r_b) over overlapping pairs
  double max_overlap_fraction = 0.0;   ///< largest δ/min(r_a, r_b), pairs and boundary
  double contacts_per_sphere = 0.0;    ///< 2·(overlapping pairs)/N (boundary not counted)
  int stages = 0;
  long fire_iterations = 0;
  /// nominal solid fraction of the lowest state found jammed (the result lies just below)
  double jammed_solid_fraction = 0.0;
};

/// `shapes`: one per grain, at scale 1 (their size distribution is kept). Throws
/// std::invalid_argument for fewer than 2 grains, a shape without spheres or volume, or a
/// non-positive radius.
JammedPacking jam_grains(const SpecimenGeometry& geometry, const std::vector<RigidShape>& shapes,
                         const JammingOptions& options);

}  // namespace arenite::sample
