// sample/overgrowth.hpp — "cement overgrowth": grains of a packing grow member spheres into
// the free pore space until the union porosity reaches a target.
//
// Promise: grow_overgrowth() adds member spheres to the grains (each grain keeps its
// first sphere, the core) in passes over the grains in seeded random order. A new member
// has one of `candidate_radii` radii evenly spaced in [min_member_radius_m, core radius],
// its centre lies within core radius + member_reach × its radius of the core centre, at
// the largest offset along one of `directions` randomly rotated directions at which it
// comes no closer than `clearance_m` to any sphere of another grain and stays inside the
// specimen; of those candidates the one adding most solid volume to the grain is taken
// (the member minus its lenses with the grain's other members; with per-grain volume
// caps, the one that fills the grain's remaining allowance best). Each pass first searches
// every grain's candidate in parallel against the state at the start of the pass, then
// takes them in the pass's random order, searching again (serially) for a grain whose
// neighbour grew within its reach earlier in the pass; a grain that found nothing in
// `retire_after_failures` passes in a row is not tried again. Growth stops once the
// measured union porosity (sample/structure.hpp) is at the target, when every grain has
// `max_spheres_per_grain` spheres, or when no grain can grow; `reached` says which.
// Nothing overlaps that did not overlap before. Same input and seed → same result, with
// any number of threads (per-grain random directions are a hash of seed, pass, grain).
// Sources and equations: docs/physics.md ("Specimen packing: cement overgrowth").
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "arenite/math/vec.hpp"
#include "arenite/sample/geometry.hpp"

namespace arenite::sample {

/// Grains as lists of world-frame sphere centres and radii; sphere 0 is the core.
struct GrainSpheres {
  std::vector<std::vector<Vec3>> centres;
  std::vector<std::vector<double>> radii;
};

struct OvergrowthOptions {
  double target_porosity = 0.22;
  /// stop when the measured porosity is within this above the target
  double stop_above_target = 0.001;
  double min_member_radius_m = 0.0;
  int max_spheres_per_grain = 4;
  double clearance_m = 0.0;  ///< smallest gap a member leaves to other grains
  /// directions tried per grain and pass (a Fibonacci lattice, randomly rotated): 64
  /// directions × 8 radii gave 10 spheres per grain at 5 000 grains where 16 × 3 needed 15
  int directions = 64;
  int candidate_radii = 8;  ///< member radii tried per direction (evenly spaced, ≥ 1)
  /// passes in a row without a candidate after which a grain is not tried again
  int retire_after_failures = 3;
  /// a member's centre lies within core radius + member_reach × member radius of the core
  /// centre (0: inside the core; < 1 keeps the member overlapping the core)
  double member_reach = 0.0;
  /// Proportional growth: per grain its volume before growth (same order as the grains;
  /// empty: no cap). Every grain may then grow to at most (1 + f) times that volume, one
  /// common f for all grains (the water level that lets the grains still able to grow
  /// add the porosity excess), so that the overgrowth keeps the grains' size ratios
  /// (equivalent radii scale by (1 + f)^(1/3)) instead of letting the grains with most
  /// pore space around them grow most.
  std::vector<double> grain_volume_m3;
  /// a grain within this fraction of its volume cap counts as full (not tried again)
  double full_fraction = 0.01;
  /// lines across a member for the volume it adds to its grain (member_added_volume)
  int added_volume_lines = 12;
  std::uint64_t seed = 1;
  /// line spacing of the per-pass porosity measurement: the mean radius of the spheres
  /// before growth over this (fixed for all passes)
  double porosity_lines_per_mean_radius = 4.0;
  std::function<void(const std::string&)> progress;
};

struct OvergrowthResult {
  double porosity_start = 1.0;
  double porosity = 1.0;  ///< measured at the end
  double porosity_uncertainty = 0.0;
  std::size_t members_added = 0;
  int passes = 0;
  bool reached = false;
  double growth_cap_fraction = 0.0;  ///< the final common f (0 without grain_volume_m3)
};

OvergrowthResult grow_overgrowth(const SpecimenGeometry& geometry, GrainSpheres& grains,
                                 const OvergrowthOptions& options);

/// Volume of the sphere (c, r) outside the spheres (centres, radii): exact chords along x
/// through a lines × lines midpoint grid over the sphere's (y, z) square, the uncovered
/// fraction of the chord sum times 4/3 π r³.
double member_added_volume(const Vec3& c, double r, const std::vector<Vec3>& centres,
                           const std::vector<double>& radii, int lines = 12);

/// Volume of the lens shared by spheres of radii a and b at centre distance d (0 when
/// apart, the smaller sphere when one contains the other).
double lens_volume(double a, double b, double d);

}  // namespace arenite::sample
