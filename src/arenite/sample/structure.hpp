// sample/structure.hpp — the structure measurements of a packing, done the way the paper
// defines them: porosity, coordination number, grain-size histogram.
//
// Promise:
//  * measure_porosity: φ = 1 − V(∪ spheres ∩ specimen) / V(specimen). The union is
//    counted once (overlaps inside clumps and at contacts do not double count) and spheres
//    are clipped by the specimen boundary. Method: lines parallel to x on a stratified
//    (jittered) grid over the specimen's (y, z) shadow; along each line the solid length
//    is exact (merged sphere chords ∩ specimen chords). The estimate is unbiased; its
//    standard error (reported) comes from the spread of neighbouring strata (collapsed
//    strata, conservative). With the default 8 lines per mean radius it is ≈ 1e-4 in φ for
//    5 000 grains in the default cylinder and ≈ 2e-5 for 100 000, which take ≈ 0.6 s on
//    one core (docs/specimen.md has the measurements).
//  * find_contacts: sphere pairs of different grains whose surfaces are within
//    gap_tolerance_m (overlaps included), found with a cell list in O(N); grain contacts are
//    the distinct grain pairs among them. coordination_number = 2 × contacts / grains.
//  * histogram / grain_size_histogram: equal-width bins, counts, out-of-range tallies.
// Inputs: centres (m), radii (m), plain std::vectors; invalid input throws
// std::invalid_argument.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "arenite/sample/geometry.hpp"

namespace arenite::sample {

struct PorosityOptions {
  /// Line spacing in y and z; 0 = automatic, mean radius / lines_per_mean_radius.
  double line_spacing_m = 0.0;
  double lines_per_mean_radius = 8.0;
  /// Jitter of the line positions inside their strata (same seed → same result).
  std::uint64_t seed = 0x5eed;
  /// Refuse to run past this many lines (memory/time guard).
  std::size_t max_lines = 50'000'000;
};

struct PorosityMeasurement {
  double porosity = 1.0;
  double solid_volume_m3 = 0.0;     ///< V(∪ spheres ∩ specimen)
  double specimen_volume_m3 = 0.0;  ///< exact, from the geometry
  double standard_error = 0.0;      ///< of `porosity` (one sigma)
  std::size_t lines = 0;            ///< lines sampled
  double line_spacing_y_m = 0.0;
  double line_spacing_z_m = 0.0;
};

PorosityMeasurement measure_porosity(const SpecimenGeometry& specimen,
                                     const std::vector<Eigen::Vector3d>& centres,
                                     const std::vector<double>& radii,
                                     const PorosityOptions& options = {});

/// Two member spheres of different grains that touch, overlap, or lie within the gap
/// tolerance. a < b; gap_m = |c_a − c_b| − r_a − r_b (negative = overlap).
struct SphereContact {
  std::size_t a = 0, b = 0;
  double gap_m = 0.0;
};

struct ContactCount {
  std::vector<SphereContact> sphere_contacts;   ///< sorted by (a, b)
  std::size_t grain_contacts = 0;               ///< distinct grain pairs in contact
  std::vector<std::size_t> contacts_per_grain;  ///< distinct neighbour grains, per grain
  std::size_t grains = 0;
};

/// `grain_of_sphere[i]` is the grain (clump) index of sphere i, in [0, grains); pass an
/// empty vector when every sphere is its own grain. Spheres of the same grain never count.
/// Throws std::invalid_argument for mismatched sizes, non-finite values, radii ≤ 0, a
/// negative or non-finite gap tolerance.
ContactCount find_contacts(const std::vector<Eigen::Vector3d>& centres,
                           const std::vector<double>& radii,
                           const std::vector<std::size_t>& grain_of_sphere, double gap_tolerance_m);

/// 2 × bonds / grains (the paper's "average coordination number"; bonds or grain
/// contacts). Throws std::invalid_argument for zero grains.
double coordination_number(std::size_t bonds, std::size_t grains);
/// 2 × grain_contacts / grains of a ContactCount.
double coordination_number(const ContactCount& contacts);
/// Mean of contacts_per_grain over the selected grains (e.g. the interior ones, away
/// from the walls where grains lack neighbours). Throws for an empty or invalid selection.
double mean_coordination_number(const ContactCount& contacts,
                                const std::vector<std::size_t>& selected_grains);

struct Histogram {
  std::vector<double> edges;         ///< bins + 1 edges, ascending
  std::vector<std::size_t> counts;   ///< per bin; bin k is [edges[k], edges[k+1]), the last closed
  std::size_t below = 0, above = 0;  ///< values outside [edges.front(), edges.back()]
  std::size_t total() const;         ///< counts + below + above
};

/// Equal-width bins over [lo, hi]. Throws for bins = 0, lo ≥ hi, non-finite bounds or values.
Histogram histogram(const std::vector<double>& values, std::size_t bins, double lo, double hi);
/// Grain radii over [min, max] of the radii (a single size gets one bin of width 1e-9·r
/// around it). Throws for no radii.
Histogram grain_size_histogram(const std::vector<double>& radii, std::size_t bins);

}  // namespace arenite::sample
