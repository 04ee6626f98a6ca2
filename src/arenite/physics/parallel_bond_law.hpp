// physics/parallel_bond_law.hpp — the parallel bond of Potyondy & Cundall (2004).
//
// Promise (docs/physics.md §3): a cement disc of radius R̄ (area A = πR̄², I = πR̄⁴/4,
// J = πR̄⁴/2) with normal and shear stiffness per area k̄n, k̄s, acting in parallel with
// the contact. One call advances it by one time step from the relative motion of b with
// respect to a at the bond centre and returns force and moment on a:
//   F̄n += k̄n A Δun (tension positive), F̄s += k̄s A Δus,
//   M̄t += k̄s J Δθt,  M̄b += k̄n I Δθb,
//   σ̄ = F̄n/A + |M̄b| R̄/I,   τ̄ = |F̄s|/A + |M̄t| R̄/J.
// The caller compares σ̄, τ̄ with the bond's strengths (a bond breaks for good).
#pragma once

#include <cmath>

#include "arenite/math/vec.hpp"
#include "arenite/physics/contact_law.hpp"

namespace arenite::physics {

inline constexpr double kPi = 3.14159265358979323846;

struct BondSection {
  double radius = 0.0;  ///< R̄, m
  double area = 0.0;    ///< A
  double inertia = 0.0; ///< I (bending)
  double polar = 0.0;   ///< J (twisting)
  static BondSection of_radius(double r) {
    return {r, kPi * r * r, 0.25 * kPi * r * r * r * r, 0.5 * kPi * r * r * r * r};
  }
};

struct BondState {
  double normal_force = 0.0;        ///< F̄n, tension positive, N
  Vec3 shear_force = Vec3::Zero();  ///< F̄s on a, N
  double twist_moment = 0.0;        ///< M̄t on a about n, N·m
  Vec3 bending_moment = Vec3::Zero();  ///< M̄b on a, N·m
};

struct BondResult {
  Vec3 force_on_a = Vec3::Zero();
  Vec3 moment_on_a = Vec3::Zero();
  double tensile_stress = 0.0;  ///< σ̄, Pa (tension positive)
  double shear_stress = 0.0;    ///< τ̄, Pa
  double strain_energy = 0.0;   ///< J
};

/// `kn_area`, `ks_area`: k̄n, k̄s in Pa/m. `v_rel`: velocity of b relative to a at the
/// bond centre; `w_rel`: ω_b − ω_a; `spin_n`: mean spin of the pair about n.
inline BondResult parallel_bond_step(const BondSection& s, double kn_area, double ks_area,
                                     const Vec3& n, const Vec3& v_rel, const Vec3& w_rel,
                                     double spin_n, double dt, BondState& st) {
  const double twist = spin_n * dt;
  rotate_into_plane(st.shear_force, n, twist);
  rotate_into_plane(st.bending_moment, n, twist);
  const double vn = v_rel.dot(n);
  const Vec3 vt = v_rel - vn * n;
  const double wn = w_rel.dot(n);
  const Vec3 wt = w_rel - wn * n;
  st.normal_force += kn_area * s.area * vn * dt;
  st.shear_force += ks_area * s.area * dt * vt;
  st.twist_moment += ks_area * s.polar * wn * dt;
  st.bending_moment += kn_area * s.inertia * dt * wt;

  BondResult r;
  r.force_on_a = st.normal_force * n + st.shear_force;
  r.moment_on_a = st.twist_moment * n + st.bending_moment;
  const double mb = st.bending_moment.norm();
  r.tensile_stress = st.normal_force / s.area + mb * s.radius / s.inertia;
  r.shear_stress = st.shear_force.norm() / s.area + std::fabs(st.twist_moment) * s.radius / s.polar;
  r.strain_energy = 0.5 * (st.normal_force * st.normal_force / (kn_area * s.area) +
                           st.shear_force.squaredNorm() / (ks_area * s.area) +
                           st.twist_moment * st.twist_moment / (ks_area * s.polar) +
                           mb * mb / (kn_area * s.inertia));
  return r;
}

}  // namespace arenite::physics
