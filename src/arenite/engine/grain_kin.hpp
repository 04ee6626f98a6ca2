// engine/grain_kin.hpp — the packed records the force loops read for a partner: per
// grain for one-sphere grains (GrainKin), per sphere for clumps (SphereKin).
#pragma once

#include "arenite/math/vec.hpp"

namespace arenite::engine {

/// Position, radius, velocity and angular velocity of a one-sphere grain: ten doubles
/// (80 bytes) in this order, so (x, r), (v, w.x) and (v.z, w) are four doubles each.
struct GrainKin {
  Vec3 x;
  double r;
  Vec3 v, w;
};
static_assert(sizeof(GrainKin) == 10 * sizeof(double), "GrainKin must be ten packed doubles");

/// What a contact or a bond of a clump's sphere reads: the sphere's position and radius,
/// its grain's centre, the inertial mass the contact law's damping uses (0 for a fixed
/// grain) and the grain's velocity and angular velocity; fourteen doubles (112 bytes), a
/// copy of sphere_pos_, sphere_rad_, grain_pos_, inertial_mass(), grain_vel_ and
/// grain_angvel_ that integrate() writes.
struct SphereKin {
  Vec3 x;
  double r;
  Vec3 xg;
  double inertial_mass;
  Vec3 v, w;
};
static_assert(sizeof(SphereKin) == 14 * sizeof(double), "SphereKin must be 14 packed doubles");

}  // namespace arenite::engine
