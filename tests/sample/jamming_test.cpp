// tests/sample/jamming_test.cpp — the FIRE jamming packer on small boxes and cylinders:
// the result is force-free (overlaps at the minimiser's zero-energy threshold), inside
// every wall, at a random-packing density just below the jamming point it reports, rigid
// clumps keep their shape, the same seed gives the same bits with one or two threads and
// another seed another packing.
#include "arenite/sample/jamming.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <numbers>

#include "arenite/model/clump_shape.hpp"
#include "arenite/sample/size_distribution.hpp"

namespace arenite::sample {
namespace {

std::vector<RigidShape> spheres(std::size_t n, std::uint64_t seed, double ratio = 1.66) {
  SeededRandom rng(seed);
  std::vector<RigidShape> s(n);
  for (auto& sh : s) {
    const double r = rng.uniform(1.0, ratio) * 1e-3;
    sh.offsets_m = {Vec3::Zero()};
    sh.radii_m = {r};
    sh.volume_m3 = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  return s;
}

/// Largest overlap / smaller radius between spheres of different grains (brute force).
double max_pair_overlap(const JammedPacking& p) {
  double mx = 0.0;
  for (std::size_t g = 0; g < p.centres.size(); ++g)
    for (std::size_t h = g + 1; h < p.centres.size(); ++h)
      for (std::size_t a = 0; a < p.centres[g].size(); ++a)
        for (std::size_t b = 0; b < p.centres[h].size(); ++b) {
          const double ra = p.radii[g][a], rb = p.radii[h][b];
          const double d = ra + rb - (p.centres[g][a] - p.centres[h][b]).norm();
          mx = std::max(mx, d / std::min(ra, rb));
        }
  return mx;
}

TEST(Jamming, SpheresInABoxAreForceFreeInsideAndAtRandomPackingDensity) {
  const CuboidSpecimen box(CuboidDimensions{0.016, 0.016, 0.016});
  JammingOptions o;
  o.seed = 4;
  const JammedPacking p = jam_grains(box, spheres(500, 4), o);
  ASSERT_EQ(p.centres.size(), 500u);
  // force-free: overlaps at the zero-energy threshold of the minimiser (E/N < 1e-11)
  EXPECT_LT(max_pair_overlap(p), 2e-4);
  EXPECT_LT(p.max_overlap_fraction, 2e-4);
  for (std::size_t g = 0; g < p.centres.size(); ++g) {
    EXPECT_LE(box.signed_distance(p.centres[g][0]), -p.radii[g][0] * (1 - 2e-4)) << g;
  }
  // a random packing of spheres in a box of ~8 diameters, walls included: loose wall
  // layers put it below the bulk random close packing (0.64)
  EXPECT_GT(p.nominal_solid_fraction, 0.54);
  EXPECT_LT(p.nominal_solid_fraction, 0.645);
  // just below the lowest jammed state found: within the bisection tolerance in radius
  EXPECT_GT(p.jammed_solid_fraction, p.nominal_solid_fraction);
  EXPECT_LT(std::cbrt(p.jammed_solid_fraction / p.nominal_solid_fraction) - 1.0,
            1.5 * o.scale_tolerance);
  // the radii keep their distribution: one common scale
  EXPECT_GT(p.scale, 0.0);
}

TEST(Jamming, ClumpsStayRigidAndInsideACylinder) {
  const CylinderSpecimen cyl(CylinderDimensions{0.014, 0.020});
  const auto& doublet = model::clump_template("doublet");
  const auto& triplet = model::clump_template("triplet");
  std::vector<RigidShape> shapes;
  SeededRandom rng(2);
  for (int i = 0; i < 300; ++i) {
    const auto& t = i % 2 ? doublet : triplet;
    const double s = rng.uniform(1.0, 1.66) * 1e-3 / t.spheres[0].radius;
    RigidShape sh;
    for (const auto& m : t.spheres) {
      sh.offsets_m.push_back(m.centre * s);
      sh.radii_m.push_back(m.radius * s);
    }
    sh.volume_m3 = t.volume * s * s * s;
    shapes.push_back(sh);
  }
  JammingOptions o;
  o.seed = 9;
  const JammedPacking p = jam_grains(cyl, shapes, o);
  ASSERT_EQ(p.centres.size(), shapes.size());
  EXPECT_LT(max_pair_overlap(p), 2e-4);
  for (std::size_t g = 0; g < p.centres.size(); ++g) {
    const RigidShape& in = shapes[p.input_index[g]];
    ASSERT_EQ(p.centres[g].size(), in.radii_m.size());
    for (std::size_t a = 0; a < in.radii_m.size(); ++a) {
      EXPECT_NEAR(p.radii[g][a], in.radii_m[a] * p.scale, 1e-15);
      EXPECT_LE(cyl.signed_distance(p.centres[g][a]), -p.radii[g][a] * (1 - 2e-4));
      for (std::size_t b = a + 1; b < in.radii_m.size(); ++b) {
        const double rest = (in.offsets_m[a] - in.offsets_m[b]).norm() * p.scale;
        EXPECT_NEAR((p.centres[g][a] - p.centres[g][b]).norm(), rest, 1e-4 * rest);
      }
    }
  }
  // rigid clumps of aspect 1.5 pack denser than spheres would here (≈ 0.55-0.60)
  EXPECT_GT(p.nominal_solid_fraction, 0.58);
}

TEST(Jamming, SameSeedSameBitsWithAnyThreadCountOtherSeedOther) {
  const CuboidSpecimen box(CuboidDimensions{0.012, 0.012, 0.012});
  JammingOptions o;
  o.seed = 21;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const JammedPacking a = jam_grains(box, spheres(200, 1), o);
  omp_set_num_threads(2);
  const JammedPacking b = jam_grains(box, spheres(200, 1), o);
  omp_set_num_threads(threads);
  o.seed = 22;
  const JammedPacking c = jam_grains(box, spheres(200, 1), o);
  ASSERT_EQ(a.centres.size(), b.centres.size());
  for (std::size_t g = 0; g < a.centres.size(); ++g) {
    ASSERT_EQ(a.centres[g][0], b.centres[g][0]) << g;
    ASSERT_EQ(a.radii[g][0], b.radii[g][0]) << g;
  }
  EXPECT_EQ(a.fire_iterations, b.fire_iterations);
  EXPECT_NE(a.centres[0][0], c.centres[0][0]);
}

TEST(Jamming, RefusesImpossibleInput) {
  const CuboidSpecimen box;
  EXPECT_THROW(jam_grains(box, spheres(1, 1), {}), std::invalid_argument);
  auto s = spheres(10, 1);
  s[3].radii_m[0] = -1.0;
  EXPECT_THROW(jam_grains(box, s, {}), std::invalid_argument);
  s = spheres(10, 1);
  s[2].volume_m3 = 0.0;
  EXPECT_THROW(jam_grains(box, s, {}), std::invalid_argument);
}

}  // namespace
}  // namespace arenite::sample
