// sample/overgrowth.hpp — "cement overgrowth": grains of a packing grow member spheres into
// the free pore space until the union porosity reaches a target.
//
// Promise: grow_overgrowth() adds member spheres to the grains (each grain keeps its
// first sphere, the core) in passes over the grains in seeded random order. A new member
// has a radius in [min_member_radius_m, core radius] (so the radius ratio of all spheres
// stays that of the cores), its centre lies within the core, at the largest offset along
// one of `directions` randomly rotated directions at which it overlaps no sphere of
// another grain (closer than `clearance_m`) and stays inside the specimen; of those
// candidates the one adding most solid volume to the grain is taken (two-sphere union
// volume minus the lenses shared with the grain's other members). Growth stops once the
// measured union porosity (sample/structure.hpp) is at the target, when every grain has
// `max_spheres_per_grain` spheres, or when no grain can grow; `reached` says which.
// Nothing overlaps that did not overlap before. Same input and seed → same result.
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
  int directions = 16;
  /// a member's centre lies within core radius + member_reach × member radius of the core
  /// centre (0: inside the core; < 1 keeps the member overlapping the core)
  double member_reach = 0.0;
  std::uint64_t seed = 1;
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
};

OvergrowthResult grow_overgrowth(const SpecimenGeometry& geometry, GrainSpheres& grains,
                                 const OvergrowthOptions& options);

/// Volume of the lens shared by spheres of radii a and b at centre distance d (0 when
/// apart, the smaller sphere when one contains the other).
double lens_volume(double a, double b, double d);

}  // namespace arenite::sample
