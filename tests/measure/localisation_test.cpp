// tests/measure/localisation_test.cpp — D²min against a hand value, an affine field (nothing
// localises), imposed shear bands of known dip (the band recovered, its grains found) and the
// failure-mode verdicts (single shear, axial splitting, conjugate shear).
#include "arenite/measure/localisation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace arenite::measure {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kD = 1e-3;               // grain spacing ("diameter"), m
constexpr double kR = 10e-3, kH = 40e-3;  // cylinder radius and height, m
constexpr double kRadius = 1.5 * kD;      // neighbour radius
const Vec3 kCentre(0.0, 0.0, 0.5 * kH);

double uniform(std::uint64_t& s) {  // deterministic, in [0, 1)
  s = s * 6364136223846793005ULL + 1442695040888963407ULL;
  return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
}

/// A jittered cubic lattice (spacing kD, jitter ±0.2 kD) filling the cylinder.
std::vector<Vec3> cylinder_cloud(std::uint64_t seed) {
  std::vector<Vec3> p;
  std::uint64_t s = seed;
  const int nr = static_cast<int>(kR / kD), nz = static_cast<int>(kH / kD);
  for (int k = 0; k <= nz; ++k)
    for (int j = -nr; j <= nr; ++j)
      for (int i = -nr; i <= nr; ++i) {
        Vec3 q(i * kD, j * kD, k * kD);
        q += 0.2 * kD * Vec3(2 * uniform(s) - 1, 2 * uniform(s) - 1, 2 * uniform(s) - 1);
        if (q.head<2>().norm() <= kR && q.z() >= 0 && q.z() <= kH) p.push_back(q);
      }
  return p;
}

/// Unit normal of a plane of dip `dip_deg` whose normal's horizontal part points along the
/// azimuth `az_deg`.
Vec3 band_normal(double dip_deg, double az_deg) {
  const double d = dip_deg * kPi / 180, a = az_deg * kPi / 180;
  return Vec3(std::sin(d) * std::cos(a), std::sin(d) * std::sin(a), std::cos(d));
}

/// Simple shear localised in a band of thickness h through the centre: the two sides slide
/// by `slip` along the band's dip line, with a linear profile across it.
Vec3 band_displacement(const Vec3& p, const Vec3& n, double h, double slip) {
  Vec3 t = Vec3::UnitZ() - n.z() * n;  // the dip line in the band
  if (t.norm() < 1e-12) t = Vec3::UnitX();
  t.normalize();
  const double s = (p - kCentre).dot(n);
  return slip * std::clamp(s / h, -0.5, 0.5) * t;
}

/// Small affine strain (axial shortening with lateral expansion and a rotation) and noise.
std::vector<Vec3> deform(const std::vector<Vec3>& ref, const std::vector<Vec3>& normals, double h,
                         double slip, double noise, std::uint64_t seed) {
  Mat3 F = Mat3::Identity();
  F(0, 0) += 4e-4;
  F(1, 1) += 4e-4;
  F(2, 2) -= 2e-3;
  F(0, 1) += 1e-4;
  F(1, 0) -= 1e-4;
  std::uint64_t s = seed;
  std::vector<Vec3> cur(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    Vec3 u = Vec3(1e-5, -2e-5, 3e-5) + (F - Mat3::Identity()) * (ref[i] - kCentre);
    for (const auto& n : normals) u += band_displacement(ref[i], n, h, slip);
    u += noise * Vec3(2 * uniform(s) - 1, 2 * uniform(s) - 1, 2 * uniform(s) - 1);
    cur[i] = ref[i] + u;
  }
  return cur;
}

LocalisationOptions options() {
  LocalisationOptions o;
  o.non_affine.neighbour_radius_m = kRadius;
  return o;
}

TEST(NonAffine, HandValueOfTheSixNeighbourStar) {
  // centre at the origin, six neighbours at ±e_x, ±e_y, ±e_z (1 mm); the +x neighbour moves
  // out by δ. Y = 2I, X = diag(2 + δ, 2, 2) → J = diag(1 + δ/2, 1, 1); the ±x residuals are
  // δ/2 each: D²min = 2 (δ/2)² = δ²/2, per neighbour δ²/12.
  const double a = 1e-3, delta = 1e-4;
  std::vector<Vec3> ref = {Vec3::Zero(),      a * Vec3::UnitX(),  -a * Vec3::UnitX(),
                           a * Vec3::UnitY(), -a * Vec3::UnitY(), a * Vec3::UnitZ(),
                           -a * Vec3::UnitZ()};
  std::vector<Vec3> cur = ref;
  cur[1].x() += delta;
  for (auto& c : cur) c += Vec3(3e-4, -1e-4, 2e-4);  // a rigid translation changes nothing
  NonAffineOptions o;
  o.neighbour_radius_m = 1.1 * a;  // the outer points see only the centre: unmeasured
  const auto f = non_affine_d2min(ref, cur, o);
  EXPECT_EQ(f.measured, 1u);
  EXPECT_EQ(f.neighbours[0], 6u);
  EXPECT_NEAR(f.d2min_m2[0], 0.5 * delta * delta, 1e-12 * delta * delta);
  EXPECT_NEAR(f.d2min_per_neighbour_m2[0], delta * delta / 12, 1e-12 * delta * delta);
  for (std::size_t i = 1; i < ref.size(); ++i) EXPECT_TRUE(std::isnan(f.d2min_m2[i])) << i;
  EXPECT_THROW(non_affine_d2min(ref, {}, o), std::invalid_argument);
  o.neighbour_radius_m = 0;
  EXPECT_THROW(non_affine_d2min(ref, cur, o), std::invalid_argument);
}

TEST(NonAffine, CoplanarNeighboursAreUnmeasured) {
  // a flat square grid: every neighbourhood lies in one plane, Y is singular
  std::vector<Vec3> ref;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) ref.push_back(Vec3(i * kD, j * kD, 0));
  NonAffineOptions o;
  o.neighbour_radius_m = kRadius;
  const auto f = non_affine_d2min(ref, ref, o);
  EXPECT_EQ(f.measured, 0u);
  const auto L = localise(ref, ref, options());
  EXPECT_FALSE(L.valid);
  EXPECT_EQ(L.failure_mode, "none");
  EXPECT_NE(L.note.find("fewer than"), std::string::npos) << L.note;
}

TEST(Localisation, AnAffineDeformationLocalisesNothing) {
  const auto ref = cylinder_cloud(1);
  const auto cur = deform(ref, {}, kD, 0.0, 0.0, 2);
  const auto L = localise(ref, cur, options());
  EXPECT_GT(L.field.measured, ref.size() * 9 / 10);
  double worst = 0;
  for (const double x : L.field.d2min_per_neighbour_m2)
    if (std::isfinite(x)) worst = std::max(worst, x);
  // the affine displacements are ~1e-5 m: the residual is rounding (~1e-20 m each)
  EXPECT_LT(worst, 1e-34);
  EXPECT_TRUE(L.localised.empty());
  EXPECT_FALSE(L.valid);
  EXPECT_EQ(L.failure_mode, "none");
}

void check_single_band(double dip_deg, double az_deg, std::uint64_t seed) {
  SCOPED_TRACE(::testing::Message() << "dip " << dip_deg << " azimuth " << az_deg);
  const auto ref = cylinder_cloud(seed);
  const Vec3 n = band_normal(dip_deg, az_deg);
  const double h = kD, slip = 0.05 * kD;
  const auto cur = deform(ref, {n}, h, slip, 1e-3 * kD, seed + 100);
  const auto L = localise(ref, cur, options());
  ASSERT_TRUE(L.valid) << L.note;
  EXPECT_NEAR(L.band.dip_deg, dip_deg, 3.0) << L.note;
  EXPECT_GT(std::fabs(L.band.plane.normal.dot(n)), std::cos(3.0 * kPi / 180));
  // the grains inside the band are found; the grains found lie within the band and one
  // neighbour radius of it (their neighbourhoods straddle the band), but for the upper tail
  // of the noise's own D²min that the robust threshold lets through (a few per mille)
  std::size_t inside = 0, inside_found = 0, outside_found = 0;
  std::vector<char> found(ref.size(), 0);
  for (const auto i : L.localised) found[i] = 1;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double s = std::fabs((ref[i] - kCentre).dot(n));
    if (s < 0.5 * h) {
      ++inside;
      inside_found += found[i];
    }
    if (found[i] && s > 0.5 * h + kRadius + 0.05 * kD) ++outside_found;
  }
  EXPECT_GT(inside, 100u);
  EXPECT_GE(inside_found, inside * 95 / 100) << inside_found << " of " << inside;
  EXPECT_LE(outside_found, L.localised.size() / 50) << L.localised.size();
  EXPECT_GE(L.band.grains, L.localised.size() * 9 / 10);
  EXPECT_GT(L.band.enrichment, 4.0);
  EXPECT_TRUE(L.banded);
  EXPECT_GT(L.band.thickness_m, h);
  EXPECT_LT(L.band.thickness_m, h + 2 * kRadius + 0.5 * kD);
  if (dip_deg >= 35 && dip_deg < 75) {
    EXPECT_EQ(L.failure_mode, "single shear") << L.mode_reason;
  }
}

TEST(Localisation, RecoversAnImposedShearBandOfKnownDip) {
  check_single_band(30, 0, 11);
  check_single_band(45, 0, 12);
  check_single_band(60, 130, 13);
}

TEST(Localisation, AVerticalBandIsAxialSplitting) {
  const auto ref = cylinder_cloud(21);
  const auto cur = deform(ref, {band_normal(90, 30)}, kD, 0.05 * kD, 1e-3 * kD, 22);
  const auto L = localise(ref, cur, options());
  ASSERT_TRUE(L.valid) << L.note;
  EXPECT_GT(L.band.dip_deg, 87.0);
  EXPECT_EQ(L.failure_mode, "axial splitting") << L.mode_reason;
}

TEST(Localisation, TwoOpposedInclinedBandsAreConjugateShear) {
  const auto ref = cylinder_cloud(31);
  const auto cur =
      deform(ref, {band_normal(55, 0), band_normal(55, 180)}, kD, 0.05 * kD, 1e-3 * kD, 32);
  const auto L = localise(ref, cur, options());
  ASSERT_TRUE(L.valid) << L.note;
  ASSERT_TRUE(L.second_band.valid) << L.mode_reason;
  EXPECT_NEAR(L.band.dip_deg, 55.0, 3.0);
  EXPECT_NEAR(L.second_band.dip_deg, 55.0, 3.0);
  EXPECT_NEAR(std::fabs(L.band.dip_direction_deg - L.second_band.dip_direction_deg), 180.0, 5.0);
  EXPECT_EQ(L.failure_mode, "conjugate shear") << L.mode_reason;
}

TEST(Localisation, ScatteredNonAffineGrainsAreDiffuse) {
  // a few hundred isolated grains kicked at random: they localise, but on no plane
  const auto ref = cylinder_cloud(41);
  auto cur = deform(ref, {}, kD, 0.0, 1e-3 * kD, 42);
  std::uint64_t s = 43;
  for (std::size_t i = 0; i < cur.size(); ++i)
    if (uniform(s) < 0.02) cur[i] += 0.05 * kD * Vec3(uniform(s), uniform(s), uniform(s));
  const auto L = localise(ref, cur, options());
  EXPECT_GT(L.localised.size(), 100u);
  EXPECT_LT(L.band.enrichment, 1.5) << L.mode_reason;
  EXPECT_EQ(L.failure_mode, "diffuse") << L.mode_reason;
}

TEST(Localisation, RandomGrainsInASlimSpecimenAreNotAVerticalBand) {
  // a slab through the axis of a cylinder only a few neighbour radii across holds half of
  // any cloud: a plane fitted by count goes there; whatever slab the band search finds, its
  // enrichment (about 1) is no band
  const auto ref = cylinder_cloud(61);
  auto cur = deform(ref, {}, kD, 0.0, 1e-3 * kD, 62);
  std::uint64_t s = 63;
  for (std::size_t i = 0; i < cur.size(); ++i)
    if (uniform(s) < 0.01) cur[i] += 0.05 * kD * Vec3(uniform(s), uniform(s), uniform(s));
  auto o = options();
  o.band_inlier_distance_m = 0.45 * kR;
  const auto L = localise(ref, cur, o);
  ASSERT_TRUE(L.band.valid) << L.note;
  EXPECT_GT(L.band.share, 0.4);
  EXPECT_LT(L.band.enrichment, 1.3);
  EXPECT_EQ(L.failure_mode, "diffuse") << L.mode_reason;
  EXPECT_TRUE(L.valid);
  EXPECT_FALSE(L.banded);
}

TEST(Localisation, SameInputSameBits) {
  const auto ref = cylinder_cloud(51);
  const auto cur = deform(ref, {band_normal(50, 200)}, kD, 0.05 * kD, 1e-3 * kD, 52);
  const auto a = localise(ref, cur, options()), b = localise(ref, cur, options());
  ASSERT_EQ(a.field.d2min_m2.size(), b.field.d2min_m2.size());
  EXPECT_EQ(std::memcmp(a.field.d2min_m2.data(), b.field.d2min_m2.data(),
                        a.field.d2min_m2.size() * sizeof(double)),
            0);
  EXPECT_EQ(a.localised, b.localised);
  EXPECT_EQ(std::memcmp(a.band.plane.normal.data(), b.band.plane.normal.data(), 3 * sizeof(double)),
            0);
  EXPECT_EQ(a.failure_mode, b.failure_mode);
}

}  // namespace
}  // namespace arenite::measure
