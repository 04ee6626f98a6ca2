// engine/bond_kernel4.hpp — the parallel-bond step, four bonds at a time, for one-sphere
// grains (partners from GrainKin) and for clumps (partners from SphereKin).
//
// Promise: bond_step4 computes, for up to four bonds, the scalar law of
// physics/parallel_bond_law.hpp (docs/physics.md §3: geometry, advance, failure test,
// force and moment) by calling that law's templates with four lanes, so every lane does
// the operations of the scalar law in the same order. The lever arms of one-sphere grains
// lie along n; a clump's sphere adds its offset from the grain's centre (the expressions
// of the general path's scalar form). tests/engine/path_equivalence_test.cpp pins the
// result to the scalar law and the two paths to each other bit for bit. A bond's result therefore
// does not depend on which lane or group it is computed in, nor on the thread count. Lanes past
// `count` read a copy of the last bond and store nothing. The vectors are GCC/Clang vector
// extensions: four doubles (one AVX register with -march=native, two SSE2 registers otherwise).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

#if defined(__AVX__)
#include <immintrin.h>
#endif

#include "arenite/engine/grain_kin.hpp"
#include "arenite/math/vec.hpp"
#include "arenite/physics/parallel_bond_law.hpp"

// Without AVX, GCC notes that passing 32-byte vectors by value changes the ABI: these
// are inline functions of this file only, never an interface. GCC reports it where the
// includer's translation unit ends, so the note stays off there too (this header is for
// engine/simulation.cpp only).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

// The helpers are always inlined: no out-of-line copy passes a vector by value.
#define ARENITE_SIMD4_INLINE inline __attribute__((always_inline))

namespace arenite::engine::simd4 {

typedef double v4d __attribute__((vector_size(32)));
typedef long long v4i __attribute__((vector_size(32)));

ARENITE_SIMD4_INLINE v4d load4(const double* p) {
  v4d r;
  std::memcpy(&r, p, sizeof r);
  return r;
}
ARENITE_SIMD4_INLINE void store4(double* p, const v4d& v) {
  std::memcpy(p, &v, sizeof v);
}
ARENITE_SIMD4_INLINE v4d splat(double x) {
  return v4d{x, x, x, x};
}
ARENITE_SIMD4_INLINE v4d select(const v4i& m, const v4d& a,
                                const v4d& b) {  // m ? a : b, lane-wise (m is 0 or −1)
  return (v4d)(((v4i)a & m) | ((v4i)b & ~m));
}
ARENITE_SIMD4_INLINE v4d vsqrt(const v4d& x) {
#if defined(__AVX__)
  __m256d r = _mm256_sqrt_pd((__m256d)x);
  return (v4d)r;
#else
  return v4d{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
#endif
}
ARENITE_SIMD4_INLINE v4d vabs(const v4d& x) {
  return (v4d)((v4i)x & v4i{0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL,
                            0x7fffffffffffffffLL});
}

}  // namespace arenite::engine::simd4

namespace arenite::physics {
/// The laws' square root and absolute value for four lanes (physics/lanes.hpp).
template <>
struct LaneMath<engine::simd4::v4d> {
  static engine::simd4::v4d sqrt(const engine::simd4::v4d& x) { return engine::simd4::vsqrt(x); }
  static engine::simd4::v4d abs(const engine::simd4::v4d& x) { return engine::simd4::vabs(x); }
};
}  // namespace arenite::physics

namespace arenite::engine::simd4 {

/// Rows r0..r3 (four doubles each) → columns c0..c3.
ARENITE_SIMD4_INLINE void transpose(const v4d& r0, const v4d& r1, const v4d& r2, const v4d& r3,
                                    v4d& c0, v4d& c1, v4d& c2, v4d& c3) {
  const v4d t0 = __builtin_shufflevector(r0, r1, 0, 4, 2, 6);
  const v4d t1 = __builtin_shufflevector(r0, r1, 1, 5, 3, 7);
  const v4d t2 = __builtin_shufflevector(r2, r3, 0, 4, 2, 6);
  const v4d t3 = __builtin_shufflevector(r2, r3, 1, 5, 3, 7);
  c0 = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
  c1 = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
  c2 = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
  c3 = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
}

using V3 = physics::V3<v4d>;

static_assert(sizeof(physics::BondState) == 8 * sizeof(double),
              "BondState must be eight packed doubles");

template <class Kin>
struct BondArraysOf {
  const Kin* kin;
  const std::uint32_t *a, *b, *slot;
  const std::uint8_t* intact;
  const double *sigma_c, *tau_c, *radius;
  physics::BondState* state;
  Vec3* other;          ///< [2 slot]: force on the non-owner grain, [2 slot + 1]: torque
  std::uint8_t* broke;  ///< 1 tensile, 2 shear
};
using BondArrays = BondArraysOf<GrainKin>;
using ClumpBondArrays = BondArraysOf<SphereKin>;

struct BondConstants {
  double dt;
  physics::ParallelBondLaw law;
};

/// Bonds k0 .. k0 + count − 1 (count 1..4). own[2 i], own[2 i + 1]: force and torque on
/// the owner (the grain of the lower sphere) of bond k0 + i, written only for an intact
/// bond that did not break. Returns whether a bond broke.
template <class Kin>
inline bool bond_step4(const BondArraysOf<Kin>& B, const BondConstants& C, std::uint32_t k0,
                       int count, Vec3* own) {
  constexpr bool clump = std::is_same_v<Kin, SphereKin>;
  static_assert(clump || std::is_same_v<Kin, GrainKin>);
  std::uint32_t k[4];
  for (int l = 0; l < 4; ++l) k[l] = k0 + static_cast<std::uint32_t>(l < count ? l : count - 1);
  const Kin* ka[4];
  const Kin* kb[4];
  for (int l = 0; l < 4; ++l) {
    ka[l] = &B.kin[B.a[k[l]]];
    kb[l] = &B.kin[B.b[k[l]]];
  }
  // (x, r), (v, w0) and (v2, w0, w1, w2) of each side, transposed
  V3 xa, xb, va, vb, wa, wb;
  v4d ra, rb, junk;
  transpose(load4(&ka[0]->x[0]), load4(&ka[1]->x[0]), load4(&ka[2]->x[0]), load4(&ka[3]->x[0]),
            xa.x, xa.y, xa.z, ra);
  transpose(load4(&kb[0]->x[0]), load4(&kb[1]->x[0]), load4(&kb[2]->x[0]), load4(&kb[3]->x[0]),
            xb.x, xb.y, xb.z, rb);
  transpose(load4(&ka[0]->v[0]), load4(&ka[1]->v[0]), load4(&ka[2]->v[0]), load4(&ka[3]->v[0]),
            va.x, va.y, va.z, wa.x);
  transpose(load4(&kb[0]->v[0]), load4(&kb[1]->v[0]), load4(&kb[2]->v[0]), load4(&kb[3]->v[0]),
            vb.x, vb.y, vb.z, wb.x);
  transpose(load4(&ka[0]->v[2]), load4(&ka[1]->v[2]), load4(&ka[2]->v[2]), load4(&ka[3]->v[2]),
            junk, junk, wa.y, wa.z);
  transpose(load4(&kb[0]->v[2]), load4(&kb[1]->v[2]), load4(&kb[2]->v[2]), load4(&kb[3]->v[2]),
            junk, junk, wb.y, wb.z);
  // bond state: (Fn, Fs) and (Mt, Mb)
  V3 s, bm;
  v4d fn, tw;
  const double* st[4];
  for (int l = 0; l < 4; ++l) st[l] = &B.state[k[l]].normal_force;
  transpose(load4(st[0]), load4(st[1]), load4(st[2]), load4(st[3]), fn, s.x, s.y, s.z);
  transpose(load4(st[0] + 4), load4(st[1] + 4), load4(st[2] + 4), load4(st[3] + 4), tw, bm.x, bm.y,
            bm.z);
  const v4d sigma_c{B.sigma_c[k[0]], B.sigma_c[k[1]], B.sigma_c[k[2]], B.sigma_c[k[3]]};
  const v4d tau_c{B.tau_c[k[0]], B.tau_c[k[1]], B.tau_c[k[2]], B.tau_c[k[3]]};
  const v4d R{B.radius[k[0]], B.radius[k[1]], B.radius[k[2]], B.radius[k[3]]};

  // the law (physics/parallel_bond_law.hpp), written once for double and four lanes:
  // geometry (n from a to b, bond centre at la from a, lb from b), the springs, failure
  const physics::ParallelBondLaw& law = C.law;
  const auto geo = physics::bond_geometry(xb - xa, ra, rb);
  const V3 n = geo.n;
  const v4d la = geo.la, lb = geo.lb;
  // velocity of b relative to a at the bond centre (one-sphere grains: lever arms la n
  // and −lb n; a clump's sphere adds its offset oa, ob from its grain's centre)
  V3 oa, ob, v;
  if constexpr (clump) {
    V3 ga, gb;
    transpose(load4(&ka[0]->xg[0]), load4(&ka[1]->xg[0]), load4(&ka[2]->xg[0]),
              load4(&ka[3]->xg[0]), ga.x, ga.y, ga.z, junk);
    transpose(load4(&kb[0]->xg[0]), load4(&kb[1]->xg[0]), load4(&kb[2]->xg[0]),
              load4(&kb[3]->xg[0]), gb.x, gb.y, gb.z, junk);
    oa = xa - ga;
    ob = xb - gb;
    v = ((vb + cross(wb, ob)) - (va + cross(wa, oa))) - cross(lb * wb + la * wa, n);
  } else {
    v = (vb - va) - cross(lb * wb + la * wa, n);
  }
  const V3 w_rel = wb - wa;
  const auto sec = physics::BondSectionOf<v4d>::of_radius(R);
  const v4d kn = law.normal_stiffness(geo.inv_radius_sum);
  const v4d ks = law.shear_stiffness(kn);
  physics::BondLanes<v4d> state{fn, s, tw, bm};
  law.advance(sec, kn, ks, n, v, w_rel, 0.5 * dot(wa + wb, n), C.dt, state);
  const auto failure = law.failure(sec, state, sigma_c, tau_c);
  const v4i tensile = (v4i)failure.tensile, sheared = (v4i)failure.sheared;
  fn = state.normal_force;
  s = state.shear_force;
  tw = state.twist_moment;
  bm = state.bending_moment;
  // forces and moments on a; torques about the grain centres
  const V3 f = physics::ParallelBondLaw::force_on_a(state, n);
  const V3 m = physics::ParallelBondLaw::moment_on_a(state, n);
  const V3 nxs = cross(n, s);
  V3 ta, tb;
  if constexpr (clump) {
    ta = cross(oa, f) + (la * nxs + m);
    tb = (lb * nxs - m) - cross(ob, f);
  } else {
    ta = la * nxs + m;
    tb = lb * nxs - m;
  }

  // which side owns the bond, which lanes carry a result
  const auto lower = [&](int l) { return B.a[k[l]] < B.b[k[l]] ? -1LL : 0LL; };
  const auto whole = [&](int l) { return B.intact[k[l]] ? -1LL : 0LL; };
  const v4i a_lower{lower(0), lower(1), lower(2), lower(3)};
  const v4i intact{whole(0), whole(1), whole(2), whole(3)};
  const v4i failed = tensile | sheared;
  const v4i live = intact & ~failed;
  const v4d zero = splat(0.0);
  // a broken bond keeps its (zero) state; a bond that breaks now keeps this step's state
  // for the crack record
  fn = select(intact, fn, zero);
  tw = select(intact, tw, zero);
  s = {select(intact, s.x, zero), select(intact, s.y, zero), select(intact, s.z, zero)};
  bm = {select(intact, bm.x, zero), select(intact, bm.y, zero), select(intact, bm.z, zero)};
  // owner's side and the other side (zero unless the bond carries load this step)
  const V3 mf{-f.x, -f.y, -f.z};
  const V3 own_f{select(a_lower, f.x, mf.x), select(a_lower, f.y, mf.y),
                 select(a_lower, f.z, mf.z)};
  const V3 own_t{select(a_lower, ta.x, tb.x), select(a_lower, ta.y, tb.y),
                 select(a_lower, ta.z, tb.z)};
  const V3 oth_f{select(live, -own_f.x, zero), select(live, -own_f.y, zero),
                 select(live, -own_f.z, zero)};
  const V3 oth_t{select(live, select(a_lower, tb.x, ta.x), zero),
                 select(live, select(a_lower, tb.y, ta.y), zero),
                 select(live, select(a_lower, tb.z, ta.z), zero)};
  // back to one row per bond
  v4d st0[4], st1[4], of0[4], of1[4], ow0[4], ow1[4];
  transpose(fn, s.x, s.y, s.z, st0[0], st0[1], st0[2], st0[3]);
  transpose(tw, bm.x, bm.y, bm.z, st1[0], st1[1], st1[2], st1[3]);
  transpose(oth_f.x, oth_f.y, oth_f.z, oth_t.x, of0[0], of0[1], of0[2], of0[3]);
  transpose(oth_t.y, oth_t.z, zero, zero, of1[0], of1[1], of1[2], of1[3]);
  transpose(own_f.x, own_f.y, own_f.z, own_t.x, ow0[0], ow0[1], ow0[2], ow0[3]);
  transpose(own_t.y, own_t.z, zero, zero, ow1[0], ow1[1], ow1[2], ow1[3]);
  for (int l = 0; l < count; ++l) {
    const std::uint32_t kk = k[l];
    store4(&B.state[kk].normal_force, st0[l]);
    store4(&B.state[kk].normal_force + 4, st1[l]);
    double* o = &B.other[2 * B.slot[kk]][0];  // force, torque: six doubles
    store4(o, of0[l]);
    std::memcpy(o + 4, &of1[l], 2 * sizeof(double));
    double* w = &own[2 * l][0];  // read only for a bond that carries load
    store4(w, ow0[l]);
    std::memcpy(w + 4, &ow1[l], 2 * sizeof(double));
  }
  // breaks (rare): booked after the pass, in bond order
  bool any = false;
  for (int l = 0; l < count; ++l) {
    if (!(intact[l] & failed[l])) continue;
    B.broke[k[l]] = static_cast<std::uint8_t>(tensile[l] ? 1 : 2);
    any = true;
  }
  return any;
}

}  // namespace arenite::engine::simd4
