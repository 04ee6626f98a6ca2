// physics/contact_law.hpp — the linear spring-dashpot contact with Coulomb friction.
//
// Promise (docs/physics.md §2): for a contact between "a" and "b" with unit normal n
// (from a to b), overlap δ > 0 and relative velocity v (of b with respect to a, at the
// contact point), one call advances the incremental shear spring by one time step and
// returns the force on a:
//   fn = max(0, kn δ − c vn)       c = 2 β sqrt(m_eff kn),  vn = v·n
//   Fs ← rotate(Fs) + ks v_t dt,   |Fs| ≤ μ kn δ   (Coulomb cap, slip dissipates energy)
//   F_a = −fn n + Fs
// The shear force is first carried into the current contact plane (projection, then
// the twist of the mean spin about n).
#pragma once

#include <cmath>

#include "arenite/math/vec.hpp"

namespace arenite::physics {

struct LinearContact {
  double kn = 0.0;        ///< normal stiffness, N/m
  double ks = 0.0;        ///< shear stiffness, N/m
  double friction = 0.0;  ///< μ
  double damping = 0.0;   ///< dashpot coefficient c, N·s/m
};

struct ContactResult {
  Vec3 force_on_a = Vec3::Zero();
  double normal_force = 0.0;       ///< fn ≥ 0, N
  double strain_energy = 0.0;      ///< ½ kn δ² + ½ |Fs|²/ks, J
  double slip_dissipation = 0.0;   ///< this step, J
  double dashpot_dissipation = 0.0;///< this step, J
  bool sliding = false;
};

/// Rotates a tangential vector into the plane normal to `n` keeping its length, then
/// applies the twist angle `twist` (radians) about n.
inline void rotate_into_plane(Vec3& t, const Vec3& n, double twist) {
  // The normal turns by a tiny angle θ per step: projection changes |t| by O(θ²), far
  // below the increments, so no renormalisation (and no square root) is needed.
  t -= t.dot(n) * n;
  t += twist * n.cross(t);
}

inline ContactResult linear_contact_step(const LinearContact& law, const Vec3& n, double overlap,
                                         const Vec3& v_rel, double spin_n, double dt,
                                         Vec3& shear_force) {
  ContactResult r;
  const double vn = v_rel.dot(n);
  const double spring = law.kn * overlap;
  double fn = spring - law.damping * vn;
  if (fn < 0.0) fn = 0.0;
  // The dashpot force is what the no-tension limit leaves of c·vn; it dissipates its work
  // on the normal relative motion.
  r.dashpot_dissipation = (spring - fn) * vn * dt;
  rotate_into_plane(shear_force, n, spin_n * dt);
  const Vec3 vt = v_rel - vn * n;
  shear_force += law.ks * dt * vt;
  const double cap = law.friction * spring;
  const double inv_ks = law.ks > 0.0 ? 1.0 / law.ks : 0.0;
  const double fs2 = shear_force.squaredNorm();
  if (fs2 > cap * cap) {
    const double fs = std::sqrt(fs2);
    const double scale = cap / fs;
    r.slip_dissipation = (fs - cap) * cap * inv_ks;
    shear_force *= scale;
    r.sliding = true;
  }
  r.normal_force = fn;
  r.force_on_a = -fn * n + shear_force;
  r.strain_energy = 0.5 * spring * overlap + 0.5 * shear_force.squaredNorm() * inv_ks;
  return r;
}

/// kn = π min(Ra,Rb)² E* / (Ra+Rb) (PFC deformability form; for a rigid wall, Rb → ∞ is
/// replaced by L = Ra: kn = π Ra E*).
inline double contact_normal_stiffness(double ra, double rb, double contact_modulus_pa) {
  const double rmin = ra < rb ? ra : rb;
  return 3.14159265358979323846 * rmin * rmin * contact_modulus_pa / (ra + rb);
}
inline double wall_normal_stiffness(double r, double contact_modulus_pa) {
  return 3.14159265358979323846 * r * contact_modulus_pa;
}

}  // namespace arenite::physics
