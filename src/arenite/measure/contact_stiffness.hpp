// measure/contact_stiffness.hpp — the contact-level truth beside the photo-stress inference
// (issue 21; docs/vnotch.md "The truth beside the inference").
//
// Promise:
//   capture_pairs: every sphere pair of two different grains that touches or is bonded now,
//     with at least one grain flagged (by stable id), keyed stably (grain id and the sphere's
//     place in its grain, the lower key first): the total force on the first sphere's grain
//     from the pair (contact + intact bond), the contact point, the unit normal (first →
//     second) and whether a bond is intact; plus every grain's position and orientation by
//     stable id.
//   pair_stiffnesses(s0, s1): for each pair present in both snapshots with the same bond
//     state and whose contact is not sliding in either (a contact at its Coulomb cap has
//     no tangential stiffness to measure), the increments between them: ΔF = F1 − F0 (on the first
//     grain), the relative displacement of the contact's material point Δu = u_b − u_a with u_g =
//     x_g1 + R(q_g1 q_g0⁻¹)(c0 − x_g0) − c0 (exact rigid motion of each grain), n = the mean of the
//     two normals; kn = ΔF·n / Δu·n, ks = ΔFt·Δut / |Δut|² (t: the part ⊥ n). A pair is
//     valid when both Δu·n and |Δut| exceed `resolution` times |Δu| and both stiffnesses
//     are positive. For linear springs in parallel (the contact law and the parallel bond:
//     kn/ks = K each) every valid, non-sliding pair gives kn/ks = K exactly.
//   local_strain: the in-plane (x–z) displacement gradient fitted by Gaussian-weighted least
//     squares (kernel SD `kernel_m`, cut at 3 SD) to the displacements of the given points
//     around (px, pz); strain = its symmetric part (εxx, εzz, εxz tensor component).
#pragma once

#include <cstdint>
#include <vector>

#include "arenite/engine/simulation.hpp"

namespace arenite::measure {

struct PairForce {
  std::uint32_t grain_a = 0, sphere_a = 0;  ///< stable grain id, sphere's place in its grain
  std::uint32_t grain_b = 0, sphere_b = 0;  ///< (grain_a, sphere_a) < (grain_b, sphere_b)
  Vec3 point = Vec3::Zero(), normal = Vec3::UnitZ(), force_on_a = Vec3::Zero();
  std::uint8_t bonded = 0;
  std::uint8_t sliding = 0;  ///< the contact's shear force is within 1 % of its cap μ·Fn
};

struct PairSnapshot {
  std::vector<PairForce> pairs;         ///< sorted by key
  std::vector<Vec3> position_by_id;     ///< every grain, by stable id
  std::vector<Quat> orientation_by_id;  ///< every grain, by stable id
};

/// `of_interest_by_id[id] != 0` marks the grains whose pairs are captured (empty: all).
/// The engine keeps no orientation for a single-sphere grain (its spin needs none):
/// `single_sphere_orientation_by_id`, when given, supplies them (advance_orientations).
PairSnapshot capture_pairs(const engine::Simulation& sim,
                           const std::vector<std::uint8_t>& of_interest_by_id = {},
                           const std::vector<Quat>& single_sphere_orientation_by_id = {});

/// After a step: q ← rot(ω·dt)·q for every single-sphere grain whose id is flagged (all
/// when the flags are empty); `orientation_by_id` grows to the largest id (identity).
void advance_orientations(const engine::Simulation& sim, std::vector<Quat>& orientation_by_id,
                          const std::vector<std::uint8_t>& tracked_by_id = {});

struct PairStiffness {
  std::uint32_t grain_a = 0, grain_b = 0;
  Vec3 point = Vec3::Zero();      ///< contact point at s0
  double kn = 0.0, ks = 0.0;      ///< N/m
  double du_n = 0.0, du_t = 0.0;  ///< the increments used (m)
  bool bonded = false;
};

std::vector<PairStiffness> pair_stiffnesses(const PairSnapshot& s0, const PairSnapshot& s1,
                                            double resolution = 1e-3);

/// Summary of pair stiffnesses: means (optionally weighted), their ratio and the median of
/// the per-pair ratios.
struct StiffnessSummary {
  std::size_t pairs = 0;
  double kn_mean = 0.0, ks_mean = 0.0;  ///< N/m
  double ratio_of_means = 0.0;          ///< kn_mean / ks_mean
  double median_ratio = 0.0;            ///< median of kn/ks over the pairs
};
StiffnessSummary summarize_stiffnesses(const std::vector<PairStiffness>& p,
                                       const std::vector<double>& weights = {});

struct LocalStrain {
  bool valid = false;
  double exx = 0.0, ezz = 0.0, exz = 0.0;  ///< tensor components (extension positive)
  std::size_t points = 0;
};
LocalStrain local_strain(const std::vector<double>& x, const std::vector<double>& z,
                         const std::vector<double>& ux, const std::vector<double>& uz, double px,
                         double pz, double kernel_m);

}  // namespace arenite::measure
