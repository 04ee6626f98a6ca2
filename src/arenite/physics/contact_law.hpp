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
//
// A contact law is an object built once from a Material that interprets its own
// parameters (stiffnesses, damping, friction, energy, the stiffness for the time step)
// and is called at every site: sphere pairs of both engine paths, walls, the time step
// and the energy budget. LinearContactLaw is the engine's law; its calls are inline and
// the engine's passes are templates over the law, chosen once per pass, never per
// contact. ContactLawInterface lets a law defined outside the engine (a test, an
// experiment) be plugged in through UserContactLaw, at the price of a virtual call per
// contact in that pass only (docs/extending.md, "Adding a contact law").
#pragma once

#include <cmath>
#include <memory>
#include <utility>

#include "arenite/math/vec.hpp"
#include "arenite/model/material.hpp"

namespace arenite::physics {

struct LinearContact {
  double kn = 0.0;        ///< normal stiffness, N/m
  double ks = 0.0;        ///< shear stiffness, N/m
  double friction = 0.0;  ///< μ
  double damping = 0.0;   ///< dashpot coefficient c, N·s/m
};

struct ContactResult {
  Vec3 force_on_a = Vec3::Zero();
  double normal_force = 0.0;         ///< fn ≥ 0, N
  double strain_energy = 0.0;        ///< ½ kn δ² + ½ |Fs|²/ks, J
  double slip_dissipation = 0.0;     ///< this step, J
  double dashpot_dissipation = 0.0;  ///< this step, J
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

/// What the engine tells a law about one contact besides its kinematics: the radii (rb
/// unused for a wall), the effective inertial mass (m_a m_b/(m_a+m_b); a fixed grain or a
/// wall counts as infinitely heavy; 0 when both are fixed; filled only when the law's
/// needs_effective_mass() says so) and, for a wall, the wall's friction coefficient (a
/// sphere pair's comes from the law's Material).
struct ContactPair {
  double ra = 0.0, rb = 0.0;    ///< m
  double effective_mass = 0.0;  ///< kg
  double wall_friction = 0.0;   ///< μ of the wall
};

/// Stiffnesses for the critical time step and the wall servo, N/m.
struct ContactStiffness {
  double normal = 0.0, shear = 0.0;
};

/// The effective mass of a pair, 0 meaning fixed (infinitely heavy).
inline double effective_mass(double ma, double mb) {
  return (ma > 0 && mb > 0) ? ma * mb / (ma + mb) : (ma > mb ? ma : mb);
}

/// The linear law with the Material's parameters: kn as above (E*), ks = kn/K, μ (pairs;
/// a wall's own μ at walls), c = 2β sqrt(m_eff kn).
class LinearContactLaw {
 public:
  LinearContactLaw() = default;
  explicit LinearContactLaw(const model::Material& m)
      : modulus_pa_(m.contact_modulus_pa),
        stiffness_ratio_(m.stiffness_ratio),
        friction_(m.friction_coefficient),
        damping_ratio_(m.contact_damping_ratio) {}

  bool needs_effective_mass() const { return damping_ratio_ > 0.0; }
  ContactStiffness pair_stiffness(double ra, double rb) const {
    return with_shear(contact_normal_stiffness(ra, rb, modulus_pa_));
  }
  ContactStiffness wall_stiffness(double r) const {
    return with_shear(wall_normal_stiffness(r, modulus_pa_));
  }
  LinearContact pair_parameters(const ContactPair& p) const {
    return parameters(pair_stiffness(p.ra, p.rb), friction_, p.effective_mass);
  }
  LinearContact wall_parameters(const ContactPair& p) const {
    return parameters(wall_stiffness(p.ra), p.wall_friction, p.effective_mass);
  }
  ContactResult pair_step(const ContactPair& p, const Vec3& n, double overlap, const Vec3& v_rel,
                          double spin_n, double dt, Vec3& shear_force) const {
    return linear_contact_step(pair_parameters(p), n, overlap, v_rel, spin_n, dt, shear_force);
  }
  ContactResult wall_step(const ContactPair& p, const Vec3& n, double overlap, const Vec3& v_rel,
                          double spin_n, double dt, Vec3& shear_force) const {
    return linear_contact_step(wall_parameters(p), n, overlap, v_rel, spin_n, dt, shear_force);
  }
  /// ½ kn δ² + ½ |Fs|²/ks, J (as linear_contact_step reports it).
  double pair_strain_energy(const ContactPair& p, double overlap, const Vec3& shear_force) const {
    return strain_energy(pair_stiffness(p.ra, p.rb), overlap, shear_force);
  }
  double wall_strain_energy(const ContactPair& p, double overlap, const Vec3& shear_force) const {
    return strain_energy(wall_stiffness(p.ra), overlap, shear_force);
  }

 private:
  ContactStiffness with_shear(double kn) const { return {kn, kn / stiffness_ratio_}; }
  LinearContact parameters(const ContactStiffness& k, double friction, double meff) const {
    LinearContact c;
    c.kn = k.normal;
    c.ks = k.shear;
    c.friction = friction;
    if (damping_ratio_ > 0.0) c.damping = 2.0 * damping_ratio_ * std::sqrt(meff * k.normal);
    return c;
  }
  static double strain_energy(const ContactStiffness& k, double overlap, const Vec3& shear_force) {
    const double inv_ks = k.shear > 0.0 ? 1.0 / k.shear : 0.0;
    return 0.5 * (k.normal * overlap) * overlap + 0.5 * shear_force.squaredNorm() * inv_ks;
  }

  double modulus_pa_ = 0.0;       ///< E*
  double stiffness_ratio_ = 1.0;  ///< K = kn/ks
  double friction_ = 0.0;         ///< μ of sphere pairs
  double damping_ratio_ = 0.0;    ///< β
};

/// A contact law defined outside the engine, called through virtual functions (see the
/// file comment). The calls mean what LinearContactLaw's mean.
class ContactLawInterface {
 public:
  virtual ~ContactLawInterface() = default;
  virtual bool needs_effective_mass() const = 0;
  virtual ContactStiffness pair_stiffness(double ra, double rb) const = 0;
  virtual ContactStiffness wall_stiffness(double r) const = 0;
  virtual ContactResult pair_step(const ContactPair& p, const Vec3& n, double overlap,
                                  const Vec3& v_rel, double spin_n, double dt,
                                  Vec3& shear_force) const = 0;
  virtual ContactResult wall_step(const ContactPair& p, const Vec3& n, double overlap,
                                  const Vec3& v_rel, double spin_n, double dt,
                                  Vec3& shear_force) const = 0;
  virtual double pair_strain_energy(const ContactPair& p, double overlap,
                                    const Vec3& shear_force) const = 0;
  virtual double wall_strain_energy(const ContactPair& p, double overlap,
                                    const Vec3& shear_force) const = 0;
};

/// The engine's view of a ContactLawInterface: the same calls as LinearContactLaw.
class UserContactLaw {
 public:
  explicit UserContactLaw(std::shared_ptr<const ContactLawInterface> law) : law_(std::move(law)) {}
  bool needs_effective_mass() const { return law_->needs_effective_mass(); }
  ContactStiffness pair_stiffness(double ra, double rb) const {
    return law_->pair_stiffness(ra, rb);
  }
  ContactStiffness wall_stiffness(double r) const { return law_->wall_stiffness(r); }
  ContactResult pair_step(const ContactPair& p, const Vec3& n, double overlap, const Vec3& v_rel,
                          double spin_n, double dt, Vec3& shear_force) const {
    return law_->pair_step(p, n, overlap, v_rel, spin_n, dt, shear_force);
  }
  ContactResult wall_step(const ContactPair& p, const Vec3& n, double overlap, const Vec3& v_rel,
                          double spin_n, double dt, Vec3& shear_force) const {
    return law_->wall_step(p, n, overlap, v_rel, spin_n, dt, shear_force);
  }
  double pair_strain_energy(const ContactPair& p, double overlap, const Vec3& shear_force) const {
    return law_->pair_strain_energy(p, overlap, shear_force);
  }
  double wall_strain_energy(const ContactPair& p, double overlap, const Vec3& shear_force) const {
    return law_->wall_strain_energy(p, overlap, shear_force);
  }

 private:
  std::shared_ptr<const ContactLawInterface> law_;
};

}  // namespace arenite::physics
