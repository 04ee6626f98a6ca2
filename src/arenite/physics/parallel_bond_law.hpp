// physics/parallel_bond_law.hpp — the parallel bond of Potyondy & Cundall (2004).
//
// Promise (docs/physics.md §3): a cement disc of radius R̄ (area A = πR̄², I = πR̄⁴/4,
// J = πR̄⁴/2) with normal and shear stiffness per area k̄n, k̄s, acting in parallel with
// the contact. One call advances it by one time step from the relative motion of b with
// respect to a at the bond centre and returns force and moment on a:
//   F̄n += k̄n A Δun (tension positive), F̄s += k̄s A Δus,
//   M̄t += k̄s J Δθt,  M̄b += k̄n I Δθb,
//   σ̄ = F̄n/A + |M̄b| R̄/I,   τ̄ = |F̄s|/A + |M̄t| R̄/J.
// bond_failure compares σ̄, τ̄ with the bond's strengths (a bond breaks for good).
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

/// Peak stresses at the bond periphery: σ̄ = F̄n/A + |M̄b| R̄/I, τ̄ = |F̄s|/A + |M̄t| R̄/J.
inline double bond_tensile_stress(const BondSection& s, const BondState& st) {
  return st.normal_force / s.area + st.bending_moment.norm() * s.radius / s.inertia;
}
inline double bond_shear_stress(const BondSection& s, const BondState& st) {
  return st.shear_force.norm() / s.area + std::fabs(st.twist_moment) * s.radius / s.polar;
}
/// Strain energy stored in the bond's four springs, J.
inline double bond_strain_energy(const BondSection& s, double kn_area, double ks_area,
                                 const BondState& st) {
  return 0.5 * (st.normal_force * st.normal_force / (kn_area * s.area) +
                st.shear_force.squaredNorm() / (ks_area * s.area) +
                st.twist_moment * st.twist_moment / (ks_area * s.polar) +
                st.bending_moment.squaredNorm() / (kn_area * s.inertia));
}

/// 0 = intact, 1 = σ̄ ≥ σ̄c (tensile), 2 = τ̄ ≥ τ̄c (shear). Exact comparisons without
/// square roots (both sides multiplied by positive section constants and squared).
inline int bond_failure(const BondSection& s, const BondState& st, double sigma_c, double tau_c) {
  // σ̄ ≥ σc  ⟺  |Mb| R A ≥ (σc A − Fn) I
  const double rhs_t = (sigma_c * s.area - st.normal_force) * s.inertia;
  const double lhs_t = s.radius * s.area;
  if (rhs_t <= 0.0 || st.bending_moment.squaredNorm() * lhs_t * lhs_t >= rhs_t * rhs_t) return 1;
  // τ̄ ≥ τc  ⟺  |Fs| ≥ (τc − |Mt| R/J) A
  const double rhs_s = (tau_c * s.polar - std::fabs(st.twist_moment) * s.radius) * s.area;
  if (rhs_s <= 0.0 || st.shear_force.squaredNorm() * s.polar * s.polar >= rhs_s * rhs_s) return 2;
  return 0;
}

/// Advances the bond by one step. `kn_area`, `ks_area`: k̄n, k̄s in Pa/m. `v_rel`:
/// velocity of b relative to a at the bond centre; `w_rel`: ω_b − ω_a; `spin_n`: mean
/// spin of the pair about n. The shear force and bending moment are first carried into
/// the new bond plane (projection, then the twist about n). Returns nothing: the state
/// holds the forces on a (see bond_force_on_a / bond_moment_on_a).
inline void parallel_bond_advance(const BondSection& s, double kn_area, double ks_area,
                                  const Vec3& n, const Vec3& v_rel, const Vec3& w_rel,
                                  double spin_n, double dt, BondState& st) {
  const double twist = spin_n * dt;
  st.shear_force -= st.shear_force.dot(n) * n;
  st.shear_force += twist * n.cross(st.shear_force);
  st.bending_moment -= st.bending_moment.dot(n) * n;
  st.bending_moment += twist * n.cross(st.bending_moment);
  const double vn = v_rel.dot(n);
  const double wn = w_rel.dot(n);
  const double kn_dt = kn_area * dt, ks_dt = ks_area * dt;
  st.normal_force += kn_dt * s.area * vn;
  st.shear_force += (ks_dt * s.area) * (v_rel - vn * n);
  st.twist_moment += ks_dt * s.polar * wn;
  st.bending_moment += (kn_dt * s.inertia) * (w_rel - wn * n);
}

inline Vec3 bond_force_on_a(const BondState& st, const Vec3& n) {
  return st.normal_force * n + st.shear_force;
}
inline Vec3 bond_moment_on_a(const BondState& st, const Vec3& n) {
  return st.twist_moment * n + st.bending_moment;
}

}  // namespace arenite::physics
