// engine/grain_kin.hpp — the packed per-grain record the bond and contact loops of
// one-sphere grains read for a partner.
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

}  // namespace arenite::engine
