// physics/parallel_bond_law.hpp — the parallel bond of Potyondy & Cundall (2004).
//
// Promise (docs/physics.md §3): a cement disc of radius R̄ (area A = πR̄², I = πR̄⁴/4,
// J = πR̄⁴/2) with normal and shear stiffness per area k̄n = Ē/(Ra+Rb), k̄s = k̄n/K,
// acting in parallel with the contact. One step advances it from the relative motion of
// b with respect to a at the bond centre and gives force and moment on a:
//   F̄n += k̄n A Δun (tension positive), F̄s += k̄s A Δus,
//   M̄t += k̄s J Δθt,  M̄b += k̄n I Δθb,
//   σ̄ = F̄n/A + β̄ |M̄b| R̄/I,   τ̄ = |F̄s|/A + β̄ |M̄t| R̄/J,
// with the moment contribution factor β̄ (PFC's pb_mcf; 1 by default). The bond breaks
// for good when σ̄ ≥ σ̄c or τ̄ ≥ τ̄c, with the shear strength τ̄c = c̄ − (F̄n/A) tan φ̄ of
// the bond's cohesion c̄ (its drawn shear strength) and friction angle φ̄ (PFC's parallel
// bond; φ̄ = 0 by default: τ̄c = c̄).
//
// ParallelBondLaw, built once from a Material, is the one owner of these equations and of
// the constants they read (Ē, 1/K, λ̄, tan φ̄, β̄): the engine's general path, its four-wide kernel,
// the time step and the energy budget all call it. Its step is a template over the lane
// type (physics/lanes.hpp), written once: double and four lanes compute the same
// expressions in the same order. The free functions below are the scalar law for one
// bond, with the engine's Vec3.
#pragma once

#include <cmath>

#include "arenite/math/vec.hpp"
#include "arenite/model/material.hpp"
#include "arenite/physics/lanes.hpp"

// Instantiated for the four-lane vector type (engine/bond_kernel4.hpp), these templates
// pass and return 32-byte vectors by value; without AVX GCC notes that this ABI changed
// (GCC 4.6). They are inline code of one translation unit, never an interface.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace arenite::physics {

inline constexpr double kPi = 3.14159265358979323846;

/// R̄ and the section constants, for one bond (T = double) or for lanes.
template <class T>
struct BondSectionOf {
  T radius;   ///< R̄, m
  T area;     ///< A = πR̄², m²
  T inertia;  ///< I = πR̄⁴/4 (bending), m⁴
  T polar;    ///< J = πR̄⁴/2 (twisting), m⁴
  static BondSectionOf of_radius(const T& r) {
    return {r, kPi * r * r, 0.25 * kPi * r * r * r * r, 0.5 * kPi * r * r * r * r};
  }
};
using BondSection = BondSectionOf<double>;

struct BondState {
  double normal_force = 0.0;           ///< F̄n, tension positive, N
  Vec3 shear_force = Vec3::Zero();     ///< F̄s on a, N
  double twist_moment = 0.0;           ///< M̄t on a about n, N·m
  Vec3 bending_moment = Vec3::Zero();  ///< M̄b on a, N·m
};

/// The same state for lanes: F̄n, F̄s, M̄t, M̄b.
template <class T>
struct BondLanes {
  T normal_force;
  V3<T> shear_force;
  T twist_moment;
  V3<T> bending_moment;
};

/// Where a bond acts: n from a to b, the distance, the bond centre at la from a's centre
/// and lb from b's (the middle of the overlap or gap), and 1/(Ra+Rb) for k̄n. One division
/// serves 1/dist and 1/(Ra+Rb).
template <class T>
struct BondGeometry {
  V3<T> n;
  T dist, la, lb, inv_radius_sum;
};
template <class T>
inline BondGeometry<T> bond_geometry(const V3<T>& d, const T& ra, const T& rb) {
  BondGeometry<T> g;
  g.dist = LaneMath<T>::sqrt(dot(d, d));
  const T rsum = ra + rb;
  const T inv = 1.0 / (g.dist * rsum);
  g.n = (rsum * inv) * d;
  const T overlap = rsum - g.dist;
  g.la = ra - 0.5 * overlap;
  g.lb = g.dist - g.la;
  g.inv_radius_sum = g.dist * inv;
  return g;
}

/// Which limit a bond reached this step (0 or 1 per lane; −1 for a vector lane).
template <class M>
struct BondFailure {
  M tensile, sheared;
};

class ParallelBondLaw {
 public:
  ParallelBondLaw() = default;
  explicit ParallelBondLaw(const model::Material& m)
      : modulus_pa_(m.bond_modulus_pa),
        shear_per_normal_(1.0 / m.stiffness_ratio),
        radius_multiplier_(m.bond_radius_multiplier),
        tan_friction_(std::tan(m.bond_friction_angle_rad)),
        moment_factor_(m.bond_moment_contribution) {}

  /// R̄ = λ̄ min(Ra, Rb), m (when the builder gives none).
  double radius(double ra, double rb) const { return radius_multiplier_ * (ra < rb ? ra : rb); }
  /// k̄n = Ē/(Ra+Rb), Pa/m, from 1/(Ra+Rb) (bond_geometry's, or 1.0/(Ra+Rb)).
  template <class T>
  T normal_stiffness(const T& inv_radius_sum) const {
    return modulus_pa_ * inv_radius_sum;
  }
  double normal_stiffness(double ra, double rb) const { return normal_stiffness(1.0 / (ra + rb)); }
  /// k̄s = k̄n/K, Pa/m.
  template <class T>
  T shear_stiffness(const T& kn) const {
    return kn * shear_per_normal_;
  }

  /// One step of the four springs. v: velocity of b relative to a at the bond centre;
  /// w_rel: ω_b − ω_a; spin_n: mean spin of the pair about n. The shear force and the
  /// bending moment are first carried into the new bond plane (projection, then the twist
  /// about n).
  template <class T>
  void advance(const BondSectionOf<T>& s, const T& kn, const T& ks, const V3<T>& n, const V3<T>& v,
               const V3<T>& w_rel, const T& spin_n, double dt, BondLanes<T>& st) const {
    const T twist = spin_n * dt;
    st.shear_force = st.shear_force - dot(st.shear_force, n) * n;
    st.shear_force = st.shear_force + twist * cross(n, st.shear_force);
    st.bending_moment = st.bending_moment - dot(st.bending_moment, n) * n;
    st.bending_moment = st.bending_moment + twist * cross(n, st.bending_moment);
    const T vn = dot(v, n);
    const T wn = dot(w_rel, n);
    const T kn_dt = kn * dt, ks_dt = ks * dt;
    st.normal_force = st.normal_force + kn_dt * s.area * vn;
    st.shear_force = st.shear_force + (ks_dt * s.area) * (v - vn * n);
    st.twist_moment = st.twist_moment + ks_dt * s.polar * wn;
    st.bending_moment = st.bending_moment + (kn_dt * s.inertia) * (w_rel - wn * n);
  }

  /// σ̄ ≥ σ̄c, τ̄ ≥ τ̄c (τ̄c = c̄ − (F̄n/A) tan φ̄, c̄ = tau_c), compared exactly without
  /// square roots (both sides multiplied by positive section constants and squared). With
  /// β̄ = 1 and φ̄ = 0 the extra products are ×1 and −(±0): the same bits as without them.
  template <class T>
  auto failure(const BondSectionOf<T>& s, const BondLanes<T>& st, const T& sigma_c,
               const T& tau_c) const {
    // σ̄ ≥ σc  ⟺  β |Mb| R A ≥ (σc A − Fn) I
    const T rhs_t = (sigma_c * s.area - st.normal_force) * s.inertia;
    const T lhs_t = (moment_factor_ * s.radius) * s.area;
    const auto tensile =
        (rhs_t <= 0.0) |
        (dot(st.bending_moment, st.bending_moment) * lhs_t * lhs_t >= rhs_t * rhs_t);
    // τ̄ ≥ c − (Fn/A) tan φ  ⟺  |Fs| J ≥ (c J − β |Mt| R) A − Fn tan φ J
    const T rhs_s =
        (tau_c * s.polar - (moment_factor_ * LaneMath<T>::abs(st.twist_moment)) * s.radius) *
            s.area -
        (st.normal_force * tan_friction_) * s.polar;
    const auto sheared =
        (rhs_s <= 0.0) | (dot(st.shear_force, st.shear_force) * s.polar * s.polar >= rhs_s * rhs_s);
    return BondFailure<decltype(tensile)>{tensile, sheared};
  }

  /// The peak stresses of one bond as the failure test weighs them:
  /// σ̄ = F̄n/A + β̄ |M̄b| R̄/I, τ̄ = |F̄s|/A + β̄ |M̄t| R̄/J; and its shear strength
  /// τ̄c = c̄ − (F̄n/A) tan φ̄ for the cohesion c̄.
  double tensile_stress(const BondSectionOf<double>& s, const BondState& st) const;
  double shear_stress(const BondSectionOf<double>& s, const BondState& st) const;
  double shear_strength(const BondSectionOf<double>& s, const BondState& st,
                        double cohesion) const {
    return cohesion - st.normal_force / s.area * tan_friction_;
  }
  double tan_friction() const { return tan_friction_; }
  double moment_factor() const { return moment_factor_; }

  /// Force and moment on a: F̄n n + F̄s, M̄t n + M̄b.
  template <class T>
  static V3<T> force_on_a(const BondLanes<T>& st, const V3<T>& n) {
    return st.normal_force * n + st.shear_force;
  }
  template <class T>
  static V3<T> moment_on_a(const BondLanes<T>& st, const V3<T>& n) {
    return st.twist_moment * n + st.bending_moment;
  }

  /// Strain energy of the bond between spheres of radii ra, rb, J.
  double strain_energy(const BondSection& s, double ra, double rb, const BondState& st) const;

  /// Stiffnesses of an intact bond for the critical time step: translational k̄n A (N/m),
  /// rotational about the bond centre k̄n I + k̄s J (N·m), shear k̄s A (N/m; times the
  /// squared lever arm it adds to the rotational stiffness about a grain's centre).
  struct TimeStepStiffness {
    double normal, rotational, shear;
  };
  TimeStepStiffness time_step_stiffness(const BondSection& s, double ra, double rb) const {
    const double kn = normal_stiffness(ra, rb), ks = shear_stiffness(kn);
    return {kn * s.area, kn * s.inertia + ks * s.polar, ks * s.area};
  }

 private:
  double modulus_pa_ = 0.0;         ///< Ē
  double shear_per_normal_ = 0.0;   ///< 1/K
  double radius_multiplier_ = 1.0;  ///< λ̄
  double tan_friction_ = 0.0;       ///< tan φ̄
  double moment_factor_ = 1.0;      ///< β̄
};

inline BondLanes<double> lanes(const BondState& st) {
  return {st.normal_force, lanes(st.shear_force), st.twist_moment, lanes(st.bending_moment)};
}
inline BondState bond_state(const BondLanes<double>& st) {
  return {st.normal_force, vec3(st.shear_force), st.twist_moment, vec3(st.bending_moment)};
}

/// Peak stresses at the bond periphery: σ̄ = F̄n/A + |M̄b| R̄/I, τ̄ = |F̄s|/A + |M̄t| R̄/J.
inline double bond_tensile_stress(const BondSection& s, const BondState& st) {
  return st.normal_force / s.area + st.bending_moment.norm() * s.radius / s.inertia;
}
inline double bond_shear_stress(const BondSection& s, const BondState& st) {
  return st.shear_force.norm() / s.area + std::fabs(st.twist_moment) * s.radius / s.polar;
}
inline double ParallelBondLaw::tensile_stress(const BondSection& s, const BondState& st) const {
  return st.normal_force / s.area +
         moment_factor_ * st.bending_moment.norm() * s.radius / s.inertia;
}
inline double ParallelBondLaw::shear_stress(const BondSection& s, const BondState& st) const {
  return st.shear_force.norm() / s.area +
         moment_factor_ * std::fabs(st.twist_moment) * s.radius / s.polar;
}
/// Strain energy stored in the bond's four springs, J (k̄n, k̄s in Pa/m).
inline double bond_strain_energy(const BondSection& s, double kn_area, double ks_area,
                                 const BondState& st) {
  return 0.5 * (st.normal_force * st.normal_force / (kn_area * s.area) +
                st.shear_force.squaredNorm() / (ks_area * s.area) +
                st.twist_moment * st.twist_moment / (ks_area * s.polar) +
                st.bending_moment.squaredNorm() / (kn_area * s.inertia));
}
inline double ParallelBondLaw::strain_energy(const BondSection& s, double ra, double rb,
                                             const BondState& st) const {
  const double kn = normal_stiffness(ra, rb);
  return bond_strain_energy(s, kn, shear_stiffness(kn), st);
}

/// 0 = intact, 1 = σ̄ ≥ σ̄c (tensile), 2 = τ̄ ≥ τ̄c (shear); ParallelBondLaw::failure for
/// one bond (by default β̄ = 1, φ̄ = 0).
inline int bond_failure(const BondSection& s, const BondState& st, double sigma_c, double tau_c,
                        const ParallelBondLaw& law = ParallelBondLaw{}) {
  const auto f = law.failure(s, lanes(st), sigma_c, tau_c);
  return f.tensile ? 1 : (f.sheared ? 2 : 0);
}

/// ParallelBondLaw::advance for one bond with the engine's Vec3 and the stiffnesses given
/// (k̄n, k̄s in Pa/m).
inline void parallel_bond_advance(const BondSection& s, double kn_area, double ks_area,
                                  const Vec3& n, const Vec3& v_rel, const Vec3& w_rel,
                                  double spin_n, double dt, BondState& st) {
  BondLanes<double> l = lanes(st);
  ParallelBondLaw{}.advance(s, kn_area, ks_area, lanes(n), lanes(v_rel), lanes(w_rel), spin_n, dt,
                            l);
  st = bond_state(l);
}

inline Vec3 bond_force_on_a(const BondState& st, const Vec3& n) {
  return vec3(ParallelBondLaw::force_on_a(lanes(st), lanes(n)));
}
inline Vec3 bond_moment_on_a(const BondState& st, const Vec3& n) {
  return vec3(ParallelBondLaw::moment_on_a(lanes(st), lanes(n)));
}

}  // namespace arenite::physics

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
